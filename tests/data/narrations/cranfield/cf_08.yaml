id: cf_08
language: en
style: state_report
tts_engine: espeak-ng 1.51, voice en-gb (formant)
sample_rate: 16000
duration_s: 8.475
steps:
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: left_spacer
  target: left_peg
sentences:
- text: The separator is now on the left peg.
  start_s: 0.5
  end_s: 2.42
  step: 0
- text: The short spacer is sitting on top of it.
  start_s: 3.385
  end_s: 5.545
  step: 1
- text: Both are seated properly.
  start_s: 6.635
  end_s: 7.975
  step: null
