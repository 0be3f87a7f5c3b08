id: cf_11
language: de
style: casual_first_person
tts_engine: SVOX Pico (pico2wave) de-DE
sample_rate: 16000
duration_s: 12.105
steps:
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: insert
  part: separator
  target: left_peg
sentences:
- text: So, ich nehme jetzt mal das Messingpendel und stecke es auf die Achse in der Mitte.
  start_s: 0.5
  end_s: 5.33
  step: 0
- text: Das schwingt schön.
  start_s: 6.429
  end_s: 7.399
  step: null
- text: Und die blaue Unterlegscheibe kommt auf den linken Bolzen.
  start_s: 8.345
  end_s: 11.605
  step: 1
