id: cf_13
language: de
style: ids_spoken_self_correction
tts_engine: SVOX Pico (pico2wave) de-DE
sample_rate: 16000
duration_s: 13.537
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
sentences:
- text: Distanzscheibe auf Stift eins.
  start_s: 0.5
  end_s: 2.54
  step: 0
- text: Abstandshalter eins auf Stift zwei, nein, Entschuldigung, auf Stift eins.
  start_s: 3.791
  end_s: 9.241
  step: 1
- text: Abstandshalter zwei auf Stift zwei.
  start_s: 10.577
  end_s: 13.037
  step: 2
