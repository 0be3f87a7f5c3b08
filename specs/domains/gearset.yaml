# The gearset domain: the paper's Table I names (P, C, R, A, S), STRIPS action models.
# One source of truth for the BT checks, the virtual tick, the synthesizer and the prompts.
name: gearset
version: "1"
predicates:
  # P — object properties
  - {name: is_empty, category: unary, params: [{name: tool, kinds: [tool]}],
     description: the gripper holds nothing}
  - {name: pose_is_known, category: unary, params: [{name: obj, kinds: [part, fixed]}],
     description: perception has a current 6D pose of the object}
  # C — static constraints, given by the scene
  - {name: can_manipulate, category: constraint,
     params: [{name: tool, kinds: [tool]}, {name: part, kinds: [part]}],
     description: the tool can grasp the part}
  - {name: can_insert_to, category: constraint,
     params: [{name: part, kinds: [part]}, {name: target, kinds: [fixed]}],
     description: the part's bore fits the shaft}
  - {name: can_engage_with, category: constraint,
     params: [{name: part, kinds: [part]}, {name: target, kinds: [part]}],
     description: the part meshes with / stacks onto the other gear}
  - {name: can_place_on, category: constraint,
     params: [{name: part, kinds: [part]}, {name: target, kinds: [part, fixed]}],
     description: the part can rest on the target}
  # R — relations
  - {name: is_inserted_to, category: relation,
     params: [{name: part, kinds: [part]}, {name: target, kinds: [fixed]}]}
  - {name: is_engaged_with, category: relation,
     params: [{name: part, kinds: [part]}, {name: target, kinds: [part]}]}
  - {name: is_placed_on, category: relation,
     params: [{name: part, kinds: [part]}, {name: target, kinds: [part, fixed]}]}
  - {name: hold, category: relation,
     params: [{name: holder, kinds: [robot, tool]}, {name: held, kinds: [tool, part]}],
     description: "the robot holds (has mounted) a tool, or a tool holds a part"}

actions:
  - name: change_tool
    description: put the mounted tool back in the rack and mount another
    params:
      - {name: robot, kinds: [robot]}
      - {name: old, kinds: [tool]}
      - {name: new, kinds: [tool]}
    preconditions: ["hold(robot, old)", "is_empty(old)"]
    add: ["hold(robot, new)"]
    delete: ["hold(robot, old)"]
  - name: retrieve_pose
    description: estimate the object's 6D pose from the camera
    params: [{name: obj, kinds: [part, fixed]}]
    preconditions: []
    add: ["pose_is_known(obj)"]
    delete: []
  - name: pick_up
    description: grasp the part with the mounted tool and lift it
    params:
      - {name: robot, kinds: [robot]}
      - {name: tool, kinds: [tool]}
      - {name: part, kinds: [part]}
    preconditions: ["can_manipulate(tool, part)", "hold(robot, tool)", "is_empty(tool)", "pose_is_known(part)"]
    add: ["hold(tool, part)"]
    delete: ["is_empty(tool)"]
  - name: put_down
    description: set the held part down on the table and release it
    params:
      - {name: tool, kinds: [tool]}
      - {name: part, kinds: [part]}
    preconditions: ["hold(tool, part)"]
    add: ["is_empty(tool)"]
    delete: ["hold(tool, part)", "pose_is_known(part)"]
  - name: insert
    description: slide the held part's bore down onto the shaft and release it
    params:
      - {name: tool, kinds: [tool]}
      - {name: part, kinds: [part]}
      - {name: target, kinds: [fixed]}
    preconditions: ["can_insert_to(part, target)", "hold(tool, part)"]
    add: ["is_inserted_to(part, target)", "is_empty(tool)"]
    delete: ["hold(tool, part)"]
  - name: engage
    description: stack the held gear onto the target gear so that they mesh, and release it
    params:
      - {name: tool, kinds: [tool]}
      - {name: part, kinds: [part]}
      - {name: target, kinds: [part]}
      - {name: shaft, kinds: [fixed]}
    preconditions: ["can_engage_with(part, target)", "is_inserted_to(target, shaft)", "hold(tool, part)"]
    add: ["is_engaged_with(part, target)", "is_empty(tool)"]
    delete: ["hold(tool, part)"]
  - name: place
    description: lay the held part onto the target and release it
    params:
      - {name: tool, kinds: [tool]}
      - {name: part, kinds: [part]}
      - {name: target, kinds: [part, fixed]}
    preconditions: ["can_place_on(part, target)", "hold(tool, part)"]
    add: ["is_placed_on(part, target)", "is_empty(tool)"]
    delete: ["hold(tool, part)"]

# Each skill's verbs per language are what the offline planner reads as asking for it (German verbs as
# stems: "steck" covers steckt, stecke, gesteckt); `says` is how a reviewer words one such subtask.
# Verbs of every domain (put, take, check, turn …) are the planner's own.
skills:
  - name: insert
    action: insert
    relation: is_inserted_to
    verbs:
      en: [insert, slide, slid, thread, stick, stuck, mount, sleeve, plug, fit, push, press, shove, impale,
           install, seat, drop]
      de: [steck, gesteckt, aufsteck, aufgesteckt, einsetz, eingesetzt, einführ, eingeführt, schieb, geschoben,
           schob, aufschieb, aufgeschoben, fädel, auffädel, montier, einbau, eingebaut, aufzieh, aufgezogen,
           drück, gedrückt, steckt, drauf, rauf, drauf steck, stülp, gestülpt, aufstülp, füg, gefügt, einfüg,
           einsteck]
      zh: [插, 插入, 插进, 插到, 插上, 装, 安装, 装上, 装进, 套, 套上, 套进, 穿, 穿上, 推, 推进, 推到, 压, 压进,
           嵌, 嵌入, 塞, 插好, 装好]
    says: {en: "insert the {part} onto the {target}", de: "{part} auf {target} stecken", zh: "把{part}插到{target}上"}
  - name: engage
    action: engage
    relation: is_engaged_with
    verbs:
      en: [engage, mesh, interlock, mate, couple, meshing, intermesh, stack, interleave, gear into]
      de: [eingreif, eingegriffen, greift ein, ineinandergreif, ineinander greif, kämm, gekämmt, verzahn, verzahnt,
           eingriff, in eingriff, kupple, koppel, gekoppelt, einrast, eingerastet, rastet ein, staple, gestapelt,
           kämmen]
      zh: [啮合, 咬合, 齿合, 配合, 叠, 叠放, 叠上, 扣, 扣合, 咬住, 啮住, 衔接, 接合, 啮, 咬]
    says: {en: "engage the {part} with the {target}", de: "{part} mit {target} in Eingriff bringen",
           zh: "把{part}和{target}啮合"}
  - name: place
    action: place
    relation: is_placed_on
    verbs:
      en: [place, lay, laid, set, rest, position, lower, cover]
      de: [leg, gelegt, aufleg, aufgelegt, platzier, platziert, abdeck, abgedeckt, positionier, deck, legt, ableg,
           abgelegt]
      zh: [放, 放置, 放上, 放好, 盖上, 盖在, 摆, 摆放, 铺, 搁, 安放, 平放, 覆盖, 罩]
    says: {en: "place the {part} on the {target}", de: "{part} auf {target} legen", zh: "把{part}放到{target}上"}
