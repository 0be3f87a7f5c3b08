name: gearset_5
scene: gearset
description: the canonical full assembly
steps:
  - {skill: insert, part: gear1, target: shaft1}
  - {skill: insert, part: compound_gear, target: shaft2}
  - {skill: engage, part: gear2, target: compound_gear}
  - {skill: insert, part: gear3, target: shaft3}
  - {skill: place, part: cover_plate, target: base_plate}
