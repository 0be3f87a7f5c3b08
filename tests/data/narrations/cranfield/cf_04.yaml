id: cf_04
language: en
style: terse
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 6.303
steps:
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: pendulum
  target: pendulum_shaft
sentences:
- text: Separator, left peg.
  start_s: 0.5
  end_s: 1.92
  step: 0
- text: Pendulum, middle shaft.
  start_s: 3.018
  end_s: 4.638
  step: 1
- text: Done.
  start_s: 5.532
  end_s: 5.803
  step: null
