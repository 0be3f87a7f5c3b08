id: cf_05
language: en
style: ids_spoken
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 14.01
steps:
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: left_spacer
  target: left_peg
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: insert
  part: right_spacer
  target: right_peg
- skill: place
  part: front_plate
  target: back_plate
sentences:
- text: The separator onto peg one.
  start_s: 0.5
  end_s: 2.08
  step: 0
- text: Spacer one onto peg one.
  start_s: 3.349
  end_s: 4.789
  step: 1
- text: Pendulum onto the pendulum shaft.
  start_s: 6.228
  end_s: 8.168
  step: 2
- text: Spacer two onto peg two.
  start_s: 9.329
  end_s: 10.879
  step: 3
- text: Front plate onto the back plate.
  start_s: 11.84
  end_s: 13.51
  step: 4
