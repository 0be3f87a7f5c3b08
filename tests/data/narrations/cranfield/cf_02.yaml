id: cf_02
language: en
style: casual_first_person
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 13.822
steps:
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: insert
  part: right_spacer
  target: right_peg
sentences:
- text: Okay, so I'm grabbing the brass lever here.
  start_s: 0.5
  end_s: 2.96
  step: 0
- text: I slide it down over the shaft in the middle.
  start_s: 4.117
  end_s: 6.237
  step: 0
- text: Right, that swings freely.
  start_s: 7.46
  end_s: 8.93
  step: null
- text: And now I take the taller spacer and drop it onto the right peg.
  start_s: 10.203
  end_s: 13.322
  step: 1
