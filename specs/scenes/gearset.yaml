# The gearset scene: a Franka Panda, two grippers, a base plate with three shafts and five parts.
# World frame: the robot base at the origin, x forward, y to the robot's left, z up; the
# table top is z = 0. A pose's z is the object's bottom face (parts and plates rest at z = 0).
# "left/middle/right" are seen from the demonstrator facing the robot side of the plate, which
# matches the robot's +y / 0 / -y.
# Metal finishes are shared between parts on purpose: parts differ by size and shape.
name: gearset
domain: gearset
robot: panda
objects:
  - id: panda
    kind: robot
    geometry: {shape: robot, menagerie_model: franka_emika_panda}
    pose: {position: [0.0, 0.0, 0.0]}
  - id: parallel_gripper
    kind: tool
    # the Panda hand's own fingers: always there, nothing to mount
    geometry: {shape: gripper, max_opening: 0.08, finger_length: 0.054, finger_width: 0.02, mount: hand}
    pose: {position: [0.0, 0.0, 0.0]}
    appearance: {material: black_plastic, rgba: [0.12, 0.12, 0.13, 1.0], specular: 0.2, shininess: 0.2}
    aliases: {en: [parallel gripper, small gripper], de: [Parallelgreifer], zh: [平行夹爪]}
  - id: wide_gripper
    kind: tool
    # a finger tool waiting in its rack at this pose; the hand mounts it by its handle
    geometry: {shape: gripper, max_opening: 0.14, finger_length: 0.06, finger_width: 0.03, mount: rack, handle_material: polished_steel}
    pose: {position: [0.15, 0.45, 0.0], yaw: 1.5708}
    appearance: {material: black_plastic, rgba: [0.15, 0.15, 0.16, 1.0], specular: 0.2, shininess: 0.2}
    aliases: {en: [wide gripper, large gripper], de: [Breitgreifer], zh: [宽夹爪]}
  - id: base_plate
    kind: fixed
    geometry:
      shape: plate
      size: [0.12, 0.30, 0.012]
      # four standoffs under the cover plate's corners, clear of the gears: the cover plate rests on them
      attachments:
        - {shape: cylinder, radius: 0.005, height: 0.045, position: [0.042, 0.122, 0.012], material: polished_steel}
        - {shape: cylinder, radius: 0.005, height: 0.045, position: [-0.042, 0.122, 0.012], material: polished_steel}
        - {shape: cylinder, radius: 0.005, height: 0.045, position: [0.042, -0.122, 0.012], material: polished_steel}
        - {shape: cylinder, radius: 0.005, height: 0.045, position: [-0.042, -0.122, 0.012], material: polished_steel}
    features:
      - {type: support, name: standoffs, height: 0.057, size: [0.12, 0.30]}
    pose: {position: [0.55, 0.0, 0.0]}
    appearance: {material: anodized_aluminium, rgba: [0.55, 0.57, 0.6, 1.0], specular: 0.4, shininess: 0.4}
    aliases:
      en: [base plate, base, bottom plate]
      de: [Grundplatte, Bodenplatte]
      zh: [底板, 基板]
  - id: shaft1
    kind: fixed
    parent: base_plate
    geometry: {shape: shaft, radius: 0.006, height: 0.05}
    pose: {position: [0.55, 0.085, 0.012]}
    appearance: {material: polished_steel, rgba: [0.8, 0.8, 0.82, 1.0], specular: 0.9, shininess: 0.9}
    aliases:
      en: [left shaft, shaft one, first shaft, shaft 1]
      de: [linke Welle, Welle eins, erste Welle, Welle 1]
      zh: [左边的轴, 左轴, 一号轴, 轴一, 第一根轴]
  - id: shaft2
    kind: fixed
    parent: base_plate
    geometry: {shape: shaft, radius: 0.006, height: 0.05}
    pose: {position: [0.55, 0.0, 0.012]}
    appearance: {material: polished_steel, rgba: [0.8, 0.8, 0.82, 1.0], specular: 0.9, shininess: 0.9}
    aliases:
      en: [middle shaft, center shaft, centre shaft, shaft two, second shaft, shaft 2]
      de: [mittlere Welle, Welle zwei, zweite Welle, Welle 2]
      zh: [中间的轴, 中轴, 二号轴, 轴二, 第二根轴]
  - id: shaft3
    kind: fixed
    parent: base_plate
    geometry: {shape: shaft, radius: 0.006, height: 0.05}
    pose: {position: [0.55, -0.085, 0.012]}
    appearance: {material: polished_steel, rgba: [0.8, 0.8, 0.82, 1.0], specular: 0.9, shininess: 0.9}
    aliases:
      en: [right shaft, shaft three, third shaft, shaft 3]
      de: [rechte Welle, Welle drei, dritte Welle, Welle 3]
      zh: [右边的轴, 右轴, 三号轴, 轴三, 第三根轴]
  - id: gear1
    kind: part
    geometry: {shape: gear, radius: 0.045, thickness: 0.014, bore_radius: 0.0075, teeth: 36}
    pose: {position: [0.38, 0.22, 0.0], yaw: 0.3}
    appearance: {material: brushed_steel, rgba: [0.66, 0.67, 0.7, 1.0], specular: 0.7, shininess: 0.6}
    aliases:
      en: [large gear, big gear, gear one, first gear, gear 1]
      de: [großes Zahnrad, große Zahnrad, Zahnrad eins, erstes Zahnrad, Zahnrad 1]
      zh: [大齿轮, 一号齿轮, 齿轮一]
  - id: compound_gear
    kind: part
    geometry: {shape: gear, radius: 0.04, thickness: 0.012, bore_radius: 0.0075, teeth: 32,
               layers: [[0.022, 0.012, 18]]}
    pose: {position: [0.30, 0.05, 0.0], yaw: -0.4}
    appearance: {material: brushed_steel, rgba: [0.66, 0.67, 0.7, 1.0], specular: 0.7, shininess: 0.6}
    aliases:
      en: [double gear, compound gear, two-layer gear, stacked gear, dual gear]
      de: [Doppelzahnrad, Stufenzahnrad, doppeltes Zahnrad, Verbundzahnrad]
      zh: [双层齿轮, 复合齿轮, 双联齿轮, 双齿轮]
  - id: gear2
    kind: part
    geometry: {shape: gear, radius: 0.03, thickness: 0.012, bore_radius: 0.0075, teeth: 24}
    pose: {position: [0.30, -0.12, 0.0], yaw: 0.9}
    appearance: {material: dark_steel, rgba: [0.5, 0.51, 0.54, 1.0], specular: 0.6, shininess: 0.5}
    aliases:
      en: [medium gear, mid-size gear, medium-sized gear, gear two, second gear, gear 2]
      de: [mittleres Zahnrad, mittelgroßes Zahnrad, Zahnrad zwei, zweites Zahnrad, Zahnrad 2]
      zh: [中齿轮, 中等齿轮, 中号齿轮, 二号齿轮, 齿轮二]
  - id: gear3
    kind: part
    geometry: {shape: gear, radius: 0.022, thickness: 0.012, bore_radius: 0.0075, teeth: 18}
    pose: {position: [0.40, -0.24, 0.0], yaw: -1.1}
    appearance: {material: dark_steel, rgba: [0.5, 0.51, 0.54, 1.0], specular: 0.6, shininess: 0.5}
    aliases:
      en: [small gear, little gear, tiny gear, gear three, third gear, gear 3]
      de: [kleines Zahnrad, kleine Zahnrad, Zahnrad drei, drittes Zahnrad, Zahnrad 3]
      zh: [小齿轮, 三号齿轮, 齿轮三]
  - id: cover_plate
    kind: part
    geometry: {shape: plate, size: [0.10, 0.26, 0.006], holes: [[0.0, 0.085], [0.0, 0.0], [0.0, -0.085]],
               hole_radius: 0.0095}
    pose: {position: [0.22, -0.30, 0.0], yaw: 0.0}
    appearance: {material: anodized_aluminium, rgba: [0.55, 0.57, 0.6, 1.0], specular: 0.4, shininess: 0.4}
    aliases:
      en: [cover plate, cover, top plate, lid]
      de: [Deckplatte, Abdeckplatte, Deckel]
      zh: [盖板, 顶板, 盖子]

# What narrators call this scene's kinds of things, per language (schemas/words.py). An object's kind is the
# noun in its aliases; a synonym listed here works in every alias and narration. Words under a noun and a
# modifier mean both ("lid": a plate, the cover one). German words as stems where they inflect.
words:
  nouns:
    gear:
      en: [gear, gears, cog, cogs, cogwheel, gearwheel, wheel, wheels, sprocket, pinion, spur gear, gear wheel]
      de: [Zahnrad, Zahnräder, Zahnrads, Rad, Räder, Ritzel, Zahnkranz, Getrieberad, Zahnrädchen, Rädchen]
      zh: [齿轮, 轮, 轮子, 齿轮片, 轮盘, 牙轮, 小轮, 大轮, 齿盘, 轮儿]
    shaft:
      en: [shaft, shafts, axle, axles, spindle, pin, pins, rod, rods, post, posts, peg, pegs, axis, arbor, stud,
           pole, spike]
      de: [Welle, Wellen, Achse, Achsen, Stift, Stifte, Bolzen, Zapfen, Dorn, Spindel, Stange, Pin, Schaft, Stab, Säule]
      zh: [轴, 轴杆, 杆, 柱, 柱子, 销, 销子, 轴心, 棒, 立柱, 芯轴, 转轴, 轴承]
    plate:
      en: [plate, plates, panel, board, sheet, cover, lid, cap, top, top plate, cover plate, coverplate, base, bottom,
           baseplate, base plate, bottom plate, ground plate, mounting plate]
      de: [Platte, Platten, Blech, Tafel, Deckplatte, Abdeckplatte, Deckel, Abdeckung, Deckblech, Oberplatte, Decke,
           Deckscheibe, Abschlussplatte, Grundplatte, Bodenplatte, Basisplatte, Basis, Sockel, Boden, Unterplatte,
           Grundkörper, Montageplatte, Träger, Trägerplatte, Grund]
      zh: [板, 板子, 平板, 板件, 盖板, 盖子, 顶板, 上盖, 盖, 面板, 顶盖, 盖片, 封板, 底板, 基板, 底座, 底盘, 底部, 基座, 底,
           座板, 母板]
  modifiers:
    cover:
      en: [cover, lid, cap, top, top plate, cover plate, coverplate]
      de: [Deckplatte, Abdeckplatte, Deckel, Abdeckung, Deckblech, Oberplatte, Decke, Deckscheibe, Abschlussplatte]
      zh: [盖板, 盖子, 顶板, 上盖, 盖, 面板, 顶盖, 盖片, 封板]
    base:
      en: [base, bottom, baseplate, base plate, bottom plate, ground plate, mounting plate]
      de: [Grundplatte, Bodenplatte, Basisplatte, Basis, Sockel, Boden, Unterplatte, Grundkörper, Montageplatte,
           Träger, Trägerplatte, Grund]
      zh: [底板, 基板, 底座, 底盘, 底部, 基座, 底, 座板, 母板]
    double:
      en: [double, compound, two layer, two layered, two tier, two tiered, stacked, dual, two level, twin, layered,
           tiered, two stage, double decker, stepped, step gear, cluster, combined, two layers, two levels, two tiers,
           two decks, two stages, double layer, double layered]
      de: [doppel, doppelt, zweistufig, zweilagig, zweischichtig, stufen, verbund, gestuft, zweifach, zweistöckig,
           zwilling, doppelstock, doppeldeck, zweiteilig, kombi, kombiniert, kombinations, stufenrad, gestapelt,
           zwei ebenen, zwei stufen, zwei lagen, zwei schichten, zwei etagen]
      zh: [双层, 两层, 双联, 复合, 双, 叠层, 二层, 双重, 两级, 双级, 多层, 塔, 阶梯, 组合, 叠加]
  other:
    en: [teeth, tooth, bore, hole, holes]
    de: [Zähne, Zahn, Bohrung, Loch]
    zh: [齿, 牙齿, 孔, 洞, 螺丝]

initial_state:
  facts:
    - hold(panda, parallel_gripper)
    - is_empty(parallel_gripper)
    - is_empty(wide_gripper)
    - pose_is_known(base_plate)
    - pose_is_known(shaft1)
    - pose_is_known(shaft2)
    - pose_is_known(shaft3)

constraints:
  - can_manipulate(parallel_gripper, compound_gear)
  - can_manipulate(parallel_gripper, gear2)
  - can_manipulate(parallel_gripper, gear3)
  - can_manipulate(wide_gripper, gear1)
  - can_manipulate(wide_gripper, cover_plate)
  - can_insert_to(gear1, shaft1)
  - can_insert_to(compound_gear, shaft2)
  - can_insert_to(gear2, shaft2)
  - can_insert_to(gear3, shaft3)
  - can_engage_with(gear2, compound_gear)
  - can_place_on(cover_plate, base_plate)

# Named cameras a demonstration may be filmed from, besides the world's own "demo" (behind the robot base)
# and "realsense" (across the table, facing the robot: left and right swap). Visual evidence registers
# the footage's camera starting from these; `render-demo --camera NAME` renders from any of them.
viewpoints:
  - name: side
    position: [0.52, 0.64, 0.50]   # the robot's left (+y), looking across the plate
    target: [0.50, 0.0, 0.0]
    fovy: 45.0
  - name: opposite
    position: [1.08, 0.42, 0.60]   # the far corner of the table: left and right swap
    target: [0.48, 0.0, 0.0]
    fovy: 45.0
