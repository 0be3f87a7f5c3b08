# A Cranfield-style pendulum assembly (after the Cranfield Assembly Benchmark's simplified 9-part version:
# faceplates, pegs, a shaft, a separator and a pendulum), done top-down on a Franka Panda: the back plate lies
# on the table with its pegs and shaft standing, and every part goes on from above. Round pegs stand in for
# the benchmark's square ones; the lock pins are left out, as in most robotics uses of the benchmark.
# Order that physics enforces: the separator on the left peg under the (shorter) left spacer, the right spacer,
# the pendulum on its shaft, then the front plate, which rests on both spacers' tops and closes the shaft and
# the pegs in (nothing goes on after it).
# World frame as in every scene: robot base at the origin, x forward, y to the robot's left, z up, table z = 0.
name: cranfield
domain: cranfield
robot: panda
objects:
  - id: panda
    kind: robot
    geometry: {shape: robot, menagerie_model: franka_emika_panda}
    pose: {position: [0.0, 0.0, 0.0]}
  - id: panda_hand
    kind: tool
    geometry: {shape: gripper, max_opening: 0.08, finger_length: 0.054, finger_width: 0.02, mount: hand}
    pose: {position: [0.0, 0.0, 0.0]}
    appearance: {material: black_plastic, rgba: [0.12, 0.12, 0.13, 1.0], specular: 0.2, shininess: 0.2}
    aliases: {en: [hand, fingers, small gripper], de: [Hand, Finger], zh: [手爪, 机械手]}
  - id: plate_gripper
    kind: tool
    geometry: {shape: gripper, max_opening: 0.14, finger_length: 0.06, finger_width: 0.03, mount: rack,
               handle_material: brushed_steel}
    pose: {position: [0.15, 0.45, 0.0], yaw: 1.5708}
    appearance: {material: black_plastic, rgba: [0.15, 0.15, 0.16, 1.0], specular: 0.2, shininess: 0.2}
    aliases: {en: [plate gripper, wide gripper, large gripper], de: [Plattengreifer, Breitgreifer], zh: [宽夹爪]}
  - id: back_plate
    kind: fixed
    geometry: {shape: plate, size: [0.12, 0.28, 0.012]}
    features:
      # the front plate rests on the spacers' tops (0.012 plate + 0.030 spacers): that face is the support
      - {type: support, name: spacer_tops, height: 0.042, size: [0.12, 0.28], raised_by: [left_spacer, right_spacer]}
    pose: {position: [0.55, 0.0, 0.0]}
    appearance: {material: anodized_aluminium, rgba: [0.55, 0.57, 0.6, 1.0], specular: 0.4, shininess: 0.4}
    aliases:
      en: [back plate, base plate, back faceplate, fixture]
      de: [Rückplatte, Grundplatte, hintere Platte]
      zh: [底板, 后板]
  - id: left_peg
    kind: fixed
    parent: back_plate
    geometry: {shape: peg, radius: 0.006, height: 0.045}
    pose: {position: [0.55, 0.09, 0.012]}
    appearance: {material: brushed_steel, rgba: [0.66, 0.67, 0.7, 1.0], specular: 0.7, shininess: 0.6}
    aliases: {en: [left peg, first peg, peg one], de: [linker Stift, erster Stift], zh: [左边的销, 左销]}
  - id: pendulum_shaft
    kind: fixed
    parent: back_plate
    geometry: {shape: shaft, radius: 0.006, height: 0.05}
    pose: {position: [0.55, 0.0, 0.012]}
    appearance: {material: brushed_steel, rgba: [0.66, 0.67, 0.7, 1.0], specular: 0.7, shininess: 0.6}
    aliases: {en: [shaft, pendulum shaft, axle, middle shaft], de: [Welle, Pendelwelle, Achse], zh: [轴, 摆轴]}
  - id: right_peg
    kind: fixed
    parent: back_plate
    geometry: {shape: peg, radius: 0.006, height: 0.045}
    pose: {position: [0.55, -0.09, 0.012]}
    appearance: {material: brushed_steel, rgba: [0.66, 0.67, 0.7, 1.0], specular: 0.7, shininess: 0.6}
    aliases: {en: [right peg, second peg, peg two], de: [rechter Stift, zweiter Stift], zh: [右边的销, 右销]}
  - id: separator
    kind: part
    geometry: {shape: plate, size: [0.06, 0.06, 0.010], holes: [[0.0, 0.0]], hole_radius: 0.0085}
    pose: {position: [0.36, 0.22, 0.0], yaw: 0.3}
    appearance: {material: blue_anodized, rgba: [0.18, 0.32, 0.62, 1.0], specular: 0.4, shininess: 0.4}
    aliases: {en: [separator, washer, square washer], de: [Distanzscheibe, Trennscheibe], zh: [隔片, 垫片]}
  - id: pendulum
    kind: part
    geometry: {shape: bar, size: [0.024, 0.11, 0.008], holes: [[0.0, 0.0]], hole_radius: 0.0085}
    pose: {position: [0.30, 0.06, 0.0], yaw: 0.0}
    appearance: {material: brass, rgba: [0.78, 0.62, 0.28, 1.0], specular: 0.7, shininess: 0.6}
    aliases: {en: [pendulum, lever, swing arm], de: [Pendel, Hebel], zh: [摆锤, 摆杆]}
  - id: left_spacer
    kind: part
    # 1 cm shorter than the right one: it stands on the separator
    geometry: {shape: plate, size: [0.03, 0.03, 0.020], holes: [[0.0, 0.0]], hole_radius: 0.0085}
    pose: {position: [0.30, -0.12, 0.0], yaw: 0.0}
    appearance: {material: dark_steel, rgba: [0.5, 0.51, 0.54, 1.0], specular: 0.6, shininess: 0.5}
    aliases: {en: [left spacer, first spacer, spacer one], de: [linker Abstandshalter], zh: [左垫块]}
  - id: right_spacer
    kind: part
    geometry: {shape: plate, size: [0.03, 0.03, 0.030], holes: [[0.0, 0.0]], hole_radius: 0.0085}
    pose: {position: [0.40, -0.24, 0.0], yaw: 0.0}
    appearance: {material: dark_steel, rgba: [0.5, 0.51, 0.54, 1.0], specular: 0.6, shininess: 0.5}
    aliases: {en: [right spacer, second spacer, spacer two], de: [rechter Abstandshalter], zh: [右垫块]}
  - id: front_plate
    kind: part
    geometry: {shape: plate, size: [0.10, 0.26, 0.006], holes: [[0.0, 0.09], [0.0, 0.0], [0.0, -0.09]],
               hole_radius: 0.0095}
    pose: {position: [0.22, -0.30, 0.0], yaw: 0.0}
    appearance: {material: anodized_aluminium, rgba: [0.55, 0.57, 0.6, 1.0], specular: 0.4, shininess: 0.4}
    aliases: {en: [front plate, faceplate, front faceplate, lid], de: [Frontplatte, vordere Platte], zh: [前板, 面板]}

# What narrators call this scene's kinds of things, per language (schemas/words.py). An object's kind is the
# noun in its aliases; a synonym listed here works in every alias and narration. Words under a noun and a
# modifier mean both ("faceplate": a plate, the front one). German words as stems where they inflect.
words:
  nouns:
    peg:
      en: [peg, pegs, pin, pins, post, posts, stud, studs, dowel, dowels, stake]
      de: [Stift, Stifte, Bolzen, Zapfen, Dorn, Pin, Passstift]
      zh: [销, 销子, 销钉, 定位销, 柱, 柱子, 钉]
    shaft:
      en: [shaft, shafts, axle, axles, spindle, rod, axis, arbor, pivot]
      de: [Welle, Wellen, Achse, Achsen, Spindel, Drehachse, Pendelwelle, Pendelachse]
      zh: [轴, 轴杆, 转轴, 芯轴, 摆轴, 中轴]
    plate:
      en: [plate, plates, panel, board, sheet, faceplate, face plate, lid, cover, fixture, base, baseplate]
      de: [Platte, Platten, Blech, Tafel, Rückplatte, Grundplatte, Frontplatte, Deckplatte, Deckel, Abdeckung]
      zh: [板, 板子, 平板, 底板, 后板, 前板, 面板, 盖板, 盖子, 背板]
    separator:
      en: [separator, separators, washer, washers, shim, disc, disk]
      de: [Distanzscheibe, Trennscheibe, Scheibe, Unterlegscheibe, Beilagscheibe, Trennplatte]
      zh: [隔片, 垫片, 垫圈, 隔板, 分隔片]
    pendulum:
      en: [pendulum, pendulums, lever, swing arm, arm, bar, link]
      de: [Pendel, Hebel, Schwinge, Pendelarm, Arm, Stange]
      zh: [摆锤, 摆杆, 摆臂, 杠杆, 摆件]
    spacer:
      en: [spacer, spacers, sleeve, sleeves, bushing, standoff, block, blocks, collar]
      de: [Abstandshalter, Abstandhalter, Distanzstück, Distanzhülse, Hülse, Buchse, Klotz, Block, Distanzblock]
      zh: [垫块, 隔块, 套筒, 间隔块, 隔套]
  modifiers:
    front:
      en: [front, faceplate, face plate, lid, cover]
      de: [Frontplatte, Deckplatte, Deckel, Abdeckung, vorder, vorn]
      zh: [前板, 面板, 盖板, 盖子]
    back:
      en: [back, base, baseplate, rear, fixture]
      de: [Rückplatte, Grundplatte, Rück]
      zh: [底板, 后板, 背板]
  other:
    en: [hole, holes, bore, slot]
    de: [Loch, Bohrung]
    zh: [孔, 洞]

initial_state:
  facts:
    - hold(panda, panda_hand)
    - is_empty(panda_hand)
    - is_empty(plate_gripper)
    - pose_is_known(back_plate)
    - pose_is_known(left_peg)
    - pose_is_known(pendulum_shaft)
    - pose_is_known(right_peg)

constraints:
  - can_manipulate(panda_hand, separator)
  - can_manipulate(panda_hand, pendulum)
  - can_manipulate(panda_hand, left_spacer)
  - can_manipulate(panda_hand, right_spacer)
  - can_manipulate(plate_gripper, front_plate)
  - can_insert_to(separator, left_peg)
  - can_insert_to(pendulum, pendulum_shaft)
  - can_insert_to(left_spacer, left_peg)
  - can_insert_to(right_spacer, right_peg)
  - can_place_on(front_plate, back_plate)
