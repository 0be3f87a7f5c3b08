id: cf_06
language: en
style: casual_self_correction
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 14.318
steps:
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: right_spacer
  target: right_peg
- skill: insert
  part: left_spacer
  target: left_peg
sentences:
- text: Alright, the blue square washer goes onto the right peg, no, sorry, the left one.
  start_s: 0.5
  end_s: 5.56
  step: 0
- text: Now the tall sleeve, that one goes on the right peg.
  start_s: 6.641
  end_s: 9.301
  step: 1
- text: And the short sleeve sits on top of the washer, on the left peg.
  start_s: 10.568
  end_s: 13.818
  step: 2
