name: gearset_3
scene: gearset
description: first, second and fourth steps of the canonical assembly
steps:
  - {skill: insert, part: gear1, target: shaft1}
  - {skill: insert, part: compound_gear, target: shaft2}
  - {skill: insert, part: gear3, target: shaft3}
