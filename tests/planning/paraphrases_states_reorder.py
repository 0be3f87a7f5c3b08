"""A held-out test set for issue 31 item 3, written before the planner was changed for it: results said only
as states, and review feedback that moves steps, in English, German and Chinese, on the gearset and the
Cranfield assembly. No rule of the planner was written from these sentences; keep them out of the lexicon's
examples so the set keeps measuring generalisation.

- ``STATES``: narrations where at least one step is told only as its resulting state, with verbs and
  constructions the lexicon does not list ("is riding on", "ended up on", "is home on", "befindet sich auf",
  "ist auf … gelandet", "thront auf", "待在…上", "落在…上", "稳稳地立在…上"). Each case: (scene, language,
  sentences, the performed steps as (skill, part, target)), feasible in that order from the scene's initial
  state.
- ``REORDERS``: review feedback that moves steps ("move step 2 before step 1", "put the last step first",
  "Schritt 3 nach vorne", "前两步对调"). Each case: (scene, language, the plan the reviewer saw, the feedback,
  the plan expected after one round). The plan before holds steps the scene allows, possibly in the wrong
  order the feedback fixes; the plan after is a reordering of it that keeps the domain's precedence (gearset:
  the medium gear after the double gear is on its shaft, the cover plate last; Cranfield: the left spacer after
  the separator, the front plate last). A step that is moved ("put X last", "Schritt 3 nach vorne") leaves the
  other steps in their order: a move, not a swap with whatever step stood at the new place.
"""

from __future__ import annotations

from tests.planning.paraphrases import CG, CP, G1, G2, G3
from tests.planning.paraphrases_cranfield import FRONT, LSP, PEN, RSP, SEP

Step = tuple[str, str, str]
StateCase = tuple[str, str, list[str], list[Step]]
ReorderCase = tuple[str, str, list[Step], str, list[Step]]

STATES: list[StateCase] = [
    # ------------------------------------------------------------------ English
    (
        "gearset",
        "en",
        [
            "First the big gear.",
            "There, it's riding on the left shaft now.",
            "The small gear ended up on the right shaft.",
        ],
        [G1, G3],
    ),
    (
        "gearset",
        "en",
        [
            "The double gear has found its place on the middle shaft.",
            "And the medium gear is now locked into the double gear's teeth.",
        ],
        [CG, G2],
    ),
    ("gearset", "en", ["I pick up the little gear.", "This one stays on the right shaft."], [G3]),
    ("gearset", "en", ["Big gear is home on the left shaft.", "Double gear is home on the middle one."], [G1, CG]),
    (
        "gearset",
        "en",
        ["The large gear is perched on the left shaft now.", "The tiny gear has come to rest on the right shaft."],
        [G1, G3],
    ),
    (
        "gearset",
        "en",
        ["The small gear is on the right shaft now.", "The cover plate is on the base plate now."],
        [G3, CP],
    ),
    (
        "gearset",
        "en",
        [
            "Okay, the double gear's been pushed all the way down the middle shaft.",
            "The medium gear's now hooked into the double gear.",
            "And the lid is sitting pretty on top of the base.",
        ],
        [CG, G2, CP],
    ),
    (
        "gearset",
        "en",
        ["The big gear lives on the left shaft from now on.", "The compound gear is now parked on the centre shaft."],
        [G1, CG],
    ),
    (
        "cranfield",
        "en",
        ["The washer is already down on the left peg.", "The short spacer is now stacked on top of it, same peg."],
        [SEP, LSP],
    ),
    (
        "cranfield",
        "en",
        ["The swing arm is hanging from the pendulum shaft now.", "The tall spacer has ended up on the right peg."],
        [PEN, RSP],
    ),
    (
        "cranfield",
        "en",
        [
            "Separator's on the left pin.",
            "Left spacer's on top of that.",
            "Right spacer's on the right pin.",
            "The pendulum dangles freely on the shaft.",
            "And the faceplate has closed everything up, resting on the back plate.",
        ],
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    (
        "gearset",
        "en",
        ["On the left shaft there's now the big gear.", "And the middle shaft carries the double gear."],
        [G1, CG],
    ),
    (
        "gearset",
        "en",
        [
            "The double gear's down on the middle shaft, done.",
            "The medium gear and the double gear are now in contact, teeth in teeth.",
        ],
        [CG, G2],
    ),
    (
        "cranfield",
        "en",
        ["The pendulum shaft now holds the swing arm.", "The right peg has its tall spacer."],
        [PEN, RSP],
    ),
    # ------------------------------------------------------------------ German
    (
        "gearset",
        "de",
        [
            "Das große Zahnrad befindet sich jetzt auf der linken Welle.",
            "Das kleine Zahnrad ist auf der rechten Welle gelandet.",
        ],
        [G1, G3],
    ),
    (
        "gearset",
        "de",
        [
            "Das Doppelzahnrad thront jetzt auf der mittleren Welle.",
            "Das mittelgroße Zahnrad ist nun mit dem Doppelzahnrad verbunden.",
        ],
        [CG, G2],
    ),
    (
        "gearset",
        "de",
        ["Das kleine Zahnrad ruht jetzt auf der rechten Welle.", "Und der Deckel liegt obenauf auf der Grundplatte."],
        [G3, CP],
    ),
    (
        "gearset",
        "de",
        ["Zuerst das große Zahnrad.", "So, das hat jetzt seinen Platz auf der linken Welle gefunden."],
        [G1],
    ),
    (
        "gearset",
        "de",
        [
            "Das Doppelzahnrad steht jetzt auf der mittleren Welle.",
            "Das mittelgroße Zahnrad hat sich mit dem Doppelzahnrad verhakt.",
        ],
        [CG, G2],
    ),
    (
        "gearset",
        "de",
        [
            "Auf der linken Welle befindet sich jetzt das große Zahnrad.",
            "Auf der rechten Welle ist das kleine gelandet.",
        ],
        [G1, G3],
    ),
    (
        "gearset",
        "de",
        [
            "Das kleine Zahnrad ist auf die rechte Welle gewandert.",
            "Das große Zahnrad wohnt jetzt auf der linken Welle.",
            "Die Deckplatte ist auf der Grundplatte angekommen.",
        ],
        [G3, G1, CP],
    ),
    (
        "gearset",
        "de",
        [
            "Das Doppelzahnrad ist auf der mittleren Welle ganz unten angekommen.",
            "Das Zahnrad zwei hängt jetzt fest im Doppelzahnrad.",
        ],
        [CG, G2],
    ),
    (
        "cranfield",
        "de",
        [
            "Die Distanzscheibe befindet sich schon auf dem linken Stift.",
            "Der linke Abstandshalter ruht jetzt oben darauf, auf demselben Stift.",
        ],
        [SEP, LSP],
    ),
    (
        "cranfield",
        "de",
        ["Das Pendel baumelt jetzt an der Pendelwelle.", "Der rechte Abstandshalter thront auf dem rechten Stift."],
        [PEN, RSP],
    ),
    (
        "cranfield",
        "de",
        [
            "Die Scheibe ist auf dem linken Stift gelandet.",
            "Der linke Abstandshalter steht darauf.",
            "Der rechte Abstandshalter steht auf dem rechten Stift.",
            "Das Pendel schwingt an der Achse.",
            "Zum Schluss ruht die Frontplatte auf der Rückplatte.",
        ],
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    (
        "gearset",
        "de",
        [
            "Auf der linken Welle haben wir jetzt das große Zahnrad.",
            "Die mittlere Welle trägt jetzt das Doppelzahnrad.",
        ],
        [G1, CG],
    ),
    (
        "gearset",
        "de",
        [
            "Das Doppelzahnrad ist drauf, mittlere Welle.",
            "Das mittelgroße Zahnrad und das Doppelzahnrad greifen jetzt ineinander.",
        ],
        [CG, G2],
    ),
    (
        "cranfield",
        "de",
        ["Die Pendelwelle trägt jetzt das Pendel.", "Am rechten Stift ist jetzt der rechte Abstandshalter."],
        [PEN, RSP],
    ),
    # ------------------------------------------------------------------ Chinese
    ("gearset", "zh", ["大齿轮已经在左边的轴上了。", "小齿轮现在待在右边的轴上。"], [G1, G3]),
    ("gearset", "zh", ["双层齿轮稳稳地立在中间的轴上。", "中号齿轮现在跟双层齿轮卡在一起了。"], [CG, G2]),
    ("gearset", "zh", ["小齿轮落在右边的轴上了。", "盖板现在躺在底板上。"], [G3, CP]),
    ("gearset", "zh", ["大齿轮现在挂在左轴上。", "双层齿轮也坐到中间的轴上了。"], [G1, CG]),
    ("gearset", "zh", ["中间的轴上已经有双层齿轮了。", "右边的轴上现在是小齿轮。"], [CG, G3]),
    (
        "gearset",
        "zh",
        ["好，双层齿轮待在中轴上了。", "中齿轮跟它搭在一起了。", "最后盖子已经趴在底板上了。"],
        [CG, G2, CP],
    ),
    ("gearset", "zh", ["大齿轮已被固定在左边的轴上。", "小齿轮也稳稳当当地在右轴上了。"], [G1, G3]),
    ("gearset", "zh", ["三号齿轮现在留在三号轴上。", "一号齿轮呆在一号轴上。"], [G3, G1]),
    ("cranfield", "zh", ["隔片已经落在左边的销上了。", "左垫块现在叠在它上面。"], [SEP, LSP]),
    ("cranfield", "zh", ["摆锤现在吊在摆轴上。", "右垫块待在右边的销上。"], [PEN, RSP]),
    (
        "cranfield",
        "zh",
        ["隔片在左销上了。", "左垫块立在它上面。", "右垫块立在右销上。", "摆锤吊在轴上。", "最后前板趴在后板上。"],
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    ("gearset", "zh", ["左边的轴上现在有大齿轮了。", "中间的轴上是双层齿轮。"], [G1, CG]),
    ("gearset", "zh", ["双层齿轮在中轴上就位了。", "中齿轮和双层齿轮的齿已经吃在一起了。"], [CG, G2]),
    ("cranfield", "zh", ["摆轴上现在挂着摆锤。", "右销上已经有右垫块了。"], [PEN, RSP]),
]

REORDERS: list[ReorderCase] = [
    # ------------------------------------------------------------------ English
    ("gearset", "en", [G3, G1, CG], "Move step 2 before step 1.", [G1, G3, CG]),
    ("gearset", "en", [G1, G3, CG], "Put the last step first.", [CG, G1, G3]),
    ("gearset", "en", [G1, G2, CG], "Step 3 should come before step 2.", [G1, CG, G2]),
    ("gearset", "en", [G1, CP, G3], "Do the cover plate last.", [G1, G3, CP]),
    ("gearset", "en", [G3, G1], "Swap the first two.", [G1, G3]),
    ("gearset", "en", [CG, G1, G3, G2], "Move the fourth step up so it comes second.", [CG, G2, G1, G3]),
    ("gearset", "en", [G1, CG, G3, G2], "The medium gear has to move up one, before step 3.", [G1, CG, G2, G3]),
    ("cranfield", "en", [LSP, SEP, PEN], "The first step should come after the second.", [SEP, LSP, PEN]),
    (
        "cranfield",
        "en",
        [SEP, LSP, FRONT, RSP, PEN],
        "The front plate has to be the very last step.",
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    ("cranfield", "en", [PEN, RSP, SEP], "Do step 3 first, then the rest in the same order.", [SEP, PEN, RSP]),
    # ------------------------------------------------------------------ German
    ("gearset", "de", [G3, G1], "Die ersten beiden Schritte vertauschen.", [G1, G3]),
    ("gearset", "de", [G3, G1, CG], "Schritt 2 vor Schritt 1.", [G1, G3, CG]),
    ("gearset", "de", [G1, G3, CG], "Schritt 3 nach vorne.", [CG, G1, G3]),
    ("gearset", "de", [G3, CG, G1], "Zieh den letzten Schritt an den Anfang.", [G1, G3, CG]),
    ("gearset", "de", [G1, CP, G3], "Die Deckplatte gehört ans Ende.", [G1, G3, CP]),
    ("gearset", "de", [G1, G2, CG], "Schritt 3 muss vor Schritt 2 kommen.", [G1, CG, G2]),
    ("gearset", "de", [CG, G1, G3, G2], "Schiebe Schritt 4 direkt hinter Schritt 1.", [CG, G2, G1, G3]),
    ("cranfield", "de", [LSP, SEP, RSP], "Der zweite Schritt gehört an den Anfang.", [SEP, LSP, RSP]),
    (
        "cranfield",
        "de",
        [SEP, LSP, FRONT, PEN, RSP],
        "Die Frontplatte ganz nach hinten schieben, sie kommt zuletzt.",
        [SEP, LSP, PEN, RSP, FRONT],
    ),
    ("cranfield", "de", [PEN, SEP, LSP, RSP], "Schritt 1 ans Ende verschieben.", [SEP, LSP, RSP, PEN]),
    # ------------------------------------------------------------------ Chinese
    ("gearset", "zh", [G3, G1, CG], "把第二步移到第一步前面。", [G1, G3, CG]),
    ("gearset", "zh", [G3, G1], "前两步对调。", [G1, G3]),
    ("gearset", "zh", [G1, G3, CG], "最后一步放到最前面。", [CG, G1, G3]),
    ("gearset", "zh", [G1, G2, CG], "第三步应该在第二步之前。", [G1, CG, G2]),
    ("gearset", "zh", [G1, CP, G3], "盖板最后再盖。", [G1, G3, CP]),
    ("gearset", "zh", [CG, G1, G3, G2], "第四步挪到第一步后面。", [CG, G2, G1, G3]),
    ("gearset", "zh", [G3, G1, CG, G2], "把第一步放到最后。", [G1, CG, G2, G3]),
    ("cranfield", "zh", [LSP, SEP, PEN], "第一步应该放在第二步之后。", [SEP, LSP, PEN]),
    ("cranfield", "zh", [SEP, LSP, FRONT, RSP, PEN], "前板必须最后装，把它挪到最后。", [SEP, LSP, RSP, PEN, FRONT]),
    ("cranfield", "zh", [RSP, PEN, SEP], "先做第三步，其余顺序不变。", [SEP, RSP, PEN]),
]
