id: cf_14
language: de
style: terse_state_report
tts_engine: SVOX Pico (pico2wave) de-DE
sample_rate: 16000
duration_s: 9.257
steps:
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: insert
  part: right_spacer
  target: right_peg
sentences:
- text: Das Pendel sitzt jetzt auf seiner Welle.
  start_s: 0.5
  end_s: 2.75
  step: 0
- text: Der größere Abstandshalter steckt auf dem rechten Bolzen.
  start_s: 4.056
  end_s: 7.396
  step: 1
- text: Fertig.
  start_s: 8.207
  end_s: 8.757
  step: null
