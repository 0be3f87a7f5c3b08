id: cf_09
language: en
style: counting_sizes
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 12.604
steps:
- skill: insert
  part: right_spacer
  target: right_peg
- skill: insert
  part: pendulum
  target: pendulum_shaft
sentences:
- text: Take the taller of the two spacers.
  start_s: 0.5
  end_s: 2.4
  step: 0
- text: It goes onto the second peg from the left.
  start_s: 3.274
  end_s: 5.594
  step: 0
- text: Then the lever goes on the axle between the two pegs.
  start_s: 6.619
  end_s: 9.379
  step: 1
- text: The pendulum is now on its shaft.
  start_s: 10.485
  end_s: 12.104
  step: 1
