id: cf_03
language: en
style: past_report
tts_engine: piper-tts 1.8.0, voice en_US-joe-medium (neural, VITS)
sample_rate: 16000
duration_s: 12.315
steps:
- skill: insert
  part: right_spacer
  target: right_peg
- skill: insert
  part: separator
  target: left_peg
- skill: insert
  part: left_spacer
  target: left_peg
sentences:
- text: I first fitted the tall spacer over the right-hand peg.
  start_s: 0.5
  end_s: 3.32
  step: 0
- text: After that I threaded the blue washer onto the left peg.
  start_s: 4.227
  end_s: 7.017
  step: 1
- text: Then I put the shorter spacer on the same peg, above the washer.
  start_s: 8.335
  end_s: 11.815
  step: 2
