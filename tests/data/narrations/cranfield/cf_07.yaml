id: cf_07
language: en
style: descriptive_filler
tts_engine: espeak-ng 1.51, voice en-us (formant)
sample_rate: 16000
duration_s: 32.036
steps:
- skill: insert
  part: pendulum
  target: pendulum_shaft
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: left_spacer
  target: left_peg
- skill: insert
  part: right_spacer
  target: right_peg
- skill: place
  part: front_plate
  target: back_plate
sentences:
- text: Let me show you how this pendulum kit goes together.
  start_s: 0.5
  end_s: 3.32
  step: null
- text: The brass arm has a hole at the top; I lower it over the centre shaft.
  start_s: 4.653
  end_s: 8.603
  step: 0
- text: You can see it swing now.
  start_s: 10.083
  end_s: 11.553
  step: null
- text: Next comes the blue washer, which slides over the first peg from the left.
  start_s: 12.533
  end_s: 16.893
  step: 1
- text: On top of it, the shorter of the two spacers goes onto that same peg.
  start_s: 18.167
  end_s: 22.117
  step: 2
- text: The taller spacer belongs on the second peg, the one on the right.
  start_s: 23.351
  end_s: 26.891
  step: 3
- text: Last, the faceplate is laid over everything onto the back plate.
  start_s: 27.936
  end_s: 31.536
  step: 4
