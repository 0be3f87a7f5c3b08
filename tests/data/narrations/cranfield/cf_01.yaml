id: cf_01
language: en
style: imperative
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 19.071
steps:
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: left_spacer
  target: left_peg
- skill: insert
  part: right_spacer
  target: right_peg
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: place
  part: front_plate
  target: back_plate
sentences:
- text: First, slide the separator onto the left peg.
  start_s: 0.5
  end_s: 3.04
  step: 0
- text: Next, put the left spacer on the left peg, on top of the separator.
  start_s: 4.2
  end_s: 8.15
  step: 1
- text: Then insert the right spacer onto the right peg.
  start_s: 9.097
  end_s: 11.537
  step: 2
- text: Now hang the pendulum on the pendulum shaft.
  start_s: 12.658
  end_s: 14.828
  step: 3
- text: Finally, place the front plate on the back plate.
  start_s: 16.101
  end_s: 18.571
  step: 4
