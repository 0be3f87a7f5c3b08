id: cf_12
language: de
style: past_report
tts_engine: SVOX Pico (pico2wave) de-DE
sample_rate: 16000
duration_s: 20.609
steps:
- skill: insert
  part: right_spacer
  target: right_peg
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: left_spacer
  target: left_peg
sentences:
- text: Ich habe zuerst das höhere Distanzstück auf den rechten Stift gesteckt.
  start_s: 0.5
  end_s: 4.33
  step: 0
- text: Danach habe ich den Hebel auf die Pendelwelle geschoben.
  start_s: 5.693
  end_s: 8.713
  step: 1
- text: Anschließend habe ich die Trennscheibe auf den ersten Stift gesetzt.
  start_s: 10.12
  end_s: 13.68
  step: 2
- text: Zuletzt kam das niedrigere Distanzstück auf den linken Stift, oben auf die Scheibe.
  start_s: 15.069
  end_s: 20.109
  step: 3
