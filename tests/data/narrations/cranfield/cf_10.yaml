id: cf_10
language: de
style: imperative
tts_engine: SVOX Pico (pico2wave) de-DE
sample_rate: 16000
duration_s: 20.943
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
- text: Zuerst die Distanzscheibe auf den linken Stift stecken.
  start_s: 0.5
  end_s: 3.57
  step: 0
- text: Dann den kurzen Abstandshalter auf denselben Stift setzen.
  start_s: 4.922
  end_s: 8.172
  step: 1
- text: Danach den langen Abstandshalter auf den rechten Stift stecken.
  start_s: 9.492
  end_s: 12.972
  step: 2
- text: Jetzt das Pendel auf die Welle in der Mitte schieben.
  start_s: 13.896
  end_s: 16.536
  step: 3
- text: Zum Schluss die Frontplatte auf die Rückplatte legen.
  start_s: 17.763
  end_s: 20.443
  step: 4
