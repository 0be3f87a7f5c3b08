"""Held-out narrations written for the tests (not taken from ../shared): new wordings, passive
voice, other synonyms, self-corrections, pronouns across sentences and speech-recognition errors.

Each case: (language, sentences, expected steps as (skill, part, target)).
"""

from __future__ import annotations

G1, CG, G2, G3, CP = (
    ("insert", "gear1", "shaft1"),
    ("insert", "compound_gear", "shaft2"),
    ("engage", "gear2", "compound_gear"),
    ("insert", "gear3", "shaft3"),
    ("place", "cover_plate", "base_plate"),
)

CASES: list[tuple[str, list[str], list[tuple[str, str, str]]]] = [
    # --- English
    (
        "en",
        [
            "The large gear is slid onto the left shaft.",
            "The double gear is then mounted on the centre shaft.",
            "After that the medium gear is meshed with the double gear.",
        ],
        [G1, CG, G2],
    ),
    ("en", ["Grab the tiny cog.", "Now stick it on the rightmost axle."], [G3]),
    (
        "en",
        [
            "Let's begin.",
            "Take the stacked gear and thread it onto the middle post.",
            "Good, it's seated.",
            "Next, the mid-size gear goes on top of the stacked one.",
        ],
        [CG, G2],
    ),
    ("en", ["Put the big wheel on the left pin and the small wheel on the right pin."], [G1, G3]),
    ("en", ["Put the lid on the base.", "That's it."], [CP]),
    ("en", ["First I slide the large gear onto the right shaft, no wait, the left shaft."], [G1]),
    (
        "en",
        ["Gear three onto shaft three.", "Gear one onto shaft one.", "Cover plate on the base plate."],
        [G3, G1, CP],
    ),
    ("en", ["okay so um the compound gear goes on the middle chaff", "then the medium gear meshes with it"], [CG, G2]),
    ("en", ["insert the large gir onto the left shaft", "insert the small gear onto the write shaft"], [G1, G3]),
    (
        "en",
        [
            "Pick up the biggest gear.",
            "Lower it onto the shaft on the left.",
            "Looks fine.",
            "Then pick up the smallest one.",
            "It goes onto the shaft on the right.",
        ],
        [G1, G3],
    ),
    ("en", ["Not the left shaft but the middle one gets the two-layer gear."], [CG]),
    ("en", ["Onto the middle shaft goes the dual gear.", "Onto it, the medium-sized gear is engaged."], [CG, G2]),
    ("en", ["Finally the top plate is laid onto the bottom plate."], [CP]),
    ("en", ["I'm going to take the little gear, sorry, the big gear, and put it on the left shaft."], [G1]),
    ("en", ["Shaft two gets the compound gear.", "Shaft one gets the large gear."], [CG, G1]),
    # --- German
    (
        "de",
        [
            "Das große Zahnrad wird auf die linke Welle gesteckt.",
            "Danach wird das Doppelzahnrad auf die mittlere Welle geschoben.",
            "Zum Schluss kommt der Deckel auf die Grundplatte.",
        ],
        [G1, CG, CP],
    ),
    ("de", ["Ich nehme das kleine Rad.", "Das setze ich auf die rechte Achse."], [G3]),
    (
        "de",
        [
            "Erst kommt das Stufenzahnrad auf die Welle in der Mitte.",
            "Dann greift das mittlere Zahnrad in das Stufenzahnrad ein.",
        ],
        [CG, G2],
    ),
    ("de", ["Großes Zahnrad auf die rechte Welle, nein, Entschuldigung, auf die linke."], [G1]),
    ("de", ["Zahnrad drei auf Welle drei.", "Zahnrad eins auf Welle eins.", "Passt."], [G3, G1]),
    (
        "de",
        ["So, jetzt das kleine Zahnrad aufwelle drei stecken.", "Und die Abdeckplatte auf die Bodenplatte legen."],
        [G3, CP],
    ),
    (
        "de",
        [
            "Ich schiebe das Doppel zahnrad auf die mittlere Welle.",
            "Jetzt noch kurz prüfen.",
            "Dann das mittelgroße Zahnrad mit dem Doppelzahnrad verzahnen.",
        ],
        [CG, G2],
    ),
    (
        "de",
        ["Das größte Rad, das heißt das große Zahnrad, kommt auf die Welle auf der linken Seite der Grundplatte."],
        [G1],
    ),
    (
        "de",
        [
            "Nimm das kleinste Zahnrad und stecke es auf die rechte Welle.",
            "Sieht gut aus.",
            "Dann die Deckplatte drauflegen.",
        ],
        [G3, CP],
    ),
    # --- Chinese
    ("zh", ["先把大齿轮装到左边的轴上。", "再把小齿轮装到右边的轴上。"], [G1, G3]),
    ("zh", ["双层齿轮被插到了中间的轴上。", "然后中等齿轮和它啮合。"], [CG, G2]),
    ("zh", ["我拿起最小的齿轮。", "把它套在最右边的轴上。", "好了。"], [G3]),
    ("zh", ["大尺轮插到左边的周上。", "盖板盖到底板上。"], [G1, CP]),
    ("zh", ["把复合齿轮放到左边的轴上，不对，是中间的轴。"], [CG]),
    ("zh", ["一号齿轮插到一号轴上。", "三号齿轮插到三号轴上。"], [G1, G3]),
    ("zh", ["把大齒輪插到左邊的軸上。", "最後把蓋板放到底板上。"], [G1, CP]),
    (
        "zh",
        [
            "嗯，我们先来看看这些零件。",
            "这个双层的齿轮装到中间那根轴上。",
            "然后把中号齿轮叠上去，和双层齿轮咬合。",
            "转一下，没问题。",
        ],
        [CG, G2],
    ),
    ("zh", ["最大的齿轮放在左侧的轴上，最小的齿轮放在右侧的轴上。"], [G1, G3]),
    # --- second batch
    ("en", ["Begin by sliding the biggest gear down the left-hand shaft."], [G1]),
    (
        "en",
        [
            "The two-tiered gear should be pushed onto the central shaft.",
            "Mesh the mid-sized gear with the compound one.",
        ],
        [CG, G2],
    ),
    ("en", ["Put the tiny gear on shaft number three."], [G3]),
    ("en", ["Lastly, the cover goes over the whole thing onto the base."], [CP]),
    (
        "en",
        [
            "Okay, now we'll grab the double-decker gear and drop it over the center peg.",
            "Then I took the medium one and meshed it with the double one.",
        ],
        [CG, G2],
    ),
    ("en", ["Shaft one, large gear.", "Shaft three, small gear."], [G1, G3]),
    ("en", ["The first shaft receives the big gear."], [G1]),
    ("en", ["Next up: the little gear, right shaft."], [G3]),
    ("en", ["Insert the large gear on the left shaft, then the compound gear on the middle shaft."], [G1, CG]),
    ("en", ["Put the small gear onto the middle — I mean the right shaft."], [G3]),
    ("en", ["Insert gear three, sorry, gear one onto shaft one."], [G1]),
    ("en", ["The medium gear was engaged with the compound gear."], [G2]),
    (
        "en",
        ["First the double gear onto the middle shaft.", "The cover plate was put on top of the base plate."],
        [CG, CP],
    ),
    ("en", ["Alright, picking up the large gear now.", "Hmm, it's heavy.", "And it slides onto the left shaft."], [G1]),
    (
        "en",
        [
            "so I'm taking the big guy and sticking it on the shaft over on the left",
            "then the little guy goes on the right one",
        ],
        [G1, G3],
    ),
    ("en", ["gear one on shaft one", "gear three on shaft three", "cover plate on the base plate"], [G1, G3, CP]),
    ("en", ["Insert the large gear onto the left shift.", "Insert the double gear onto the middle shaped."], [G1, CG]),
    ("de", ["Als erstes schiebe ich das große Zahnrad auf die Welle ganz links."], [G1]),
    (
        "de",
        [
            "Das Doppelzahnrad kommt auf die mittlere Achse.",
            "Nun wird das mittlere Zahnrad mit dem Doppelrad verzahnt.",
        ],
        [CG, G2],
    ),
    ("de", ["Danach das Ritzel auf die rechte Welle.", "Zum Abschluss wird der Deckel aufgesetzt."], [G3, CP]),
    ("de", ["Ich habe das kleine Zahnrad genommen und es auf Welle drei gesteckt."], [G3]),
    ("de", ["Zahnrad eins, Welle eins.", "Doppelzahnrad, Welle zwei."], [G1, CG]),
    ("de", ["Das große Zahnrad auf die mittlere, nein, auf die linke Welle."], [G1]),
    (
        "de",
        ["Okay, los geht's.", "Ich nehme das größte Zahnrad.", "Das kommt nach links.", "Gut, das sitzt fest."],
        [G1],
    ),
    ("de", ["Jetzt das mittelgroße Rad auf das Doppelzahnrad setzen, bis es einrastet."], [G2]),
    ("de", ["Die Deckplatte lege ich zum Schluss auf die Grundplatte."], [CP]),
    ("zh", ["第一步，把大齿轮套到左边那根轴上。", "接下来把双联齿轮装在中间的轴上。"], [G1, CG]),
    ("zh", ["然后拿中号的齿轮，让它跟双联齿轮啮合。"], [G2]),
    ("zh", ["小齿轮放到三号轴。", "最后盖上盖板。"], [G3, CP]),
    ("zh", ["我把大的那个放到了左边的轴上。"], [G1]),
    ("zh", ["双层齿轮，中间的轴。", "中齿轮，和双层齿轮啮合。"], [CG, G2]),
    ("zh", ["把小齿轮插到中间……不对，插到右边的轴上。"], [G3]),
    ("zh", ["把大吃轮插到左边的洲上。", "把双成齿轮插到中间的轴上。"], [G1, CG]),
    ("zh", ["现在我们开始。", "先把最小的那个齿轮拿起来。", "然后把它装到右边。", "嗯，好了。"], [G3]),
    ("zh", ["复合齿轮装到二号轴上，中等的齿轮叠在它上面。"], [CG, G2]),
    # --- third batch: enumerations, run-on speech, passive, misheard words
    (
        "en",
        [
            "Here we have the large gear, the double gear and the small gear.",
            "First the large gear goes on the left shaft.",
        ],
        [G1],
    ),
    ("en", ["insert the large gere onto the left shaf"], [G1]),
    (
        "en",
        [
            "um so first thing the big gear goes on the left shaft then the double gear on the middle one "
            "then the medium gear on top of the double gear"
        ],
        [G1, CG, G2],
    ),
    ("en", ["The small gear was inserted onto the right shaft by me."], [G3]),
    ("en", ["As you can see, the double gear now sits on the middle shaft."], [CG]),
    ("en", ["I'll put the medium gear, the one with twenty four teeth, onto the double gear."], [G2]),
    ("en", ["Take the cover plate.", "Lay it down on the base plate so it covers the gears."], [CP]),
    ("en", ["Put the big gear on shaft two, oh no, wrong one, shaft one."], [G1]),
    ("en", ["Now mesh the medium gear and the compound gear together."], [G2]),
    ("en", ["The large gear has to go onto the left shaft first.", "It fits snugly."], [G1]),
    ("de", ["Zuerst kommt das große Zahnrat auf die linke Welle."], [G1]),
    (
        "de",
        ["ich stecke jetzt das kleine zahnrad auf die rechte welle und dann das doppelzahnrad auf die mittlere welle"],
        [G3, CG],
    ),
    ("de", ["Das Doppelzahnrad wurde von mir auf die mittlere Welle gesteckt."], [CG]),
    (
        "de",
        ["Hier sieht man das große und das kleine Zahnrad.", "Das kleine Zahnrad kommt auf die rechte Welle."],
        [G3],
    ),
    ("de", ["Dann nehme ich das mittlere Zahnrad und lasse es in das Doppelzahnrad eingreifen."], [G2]),
    ("de", ["Die Abdeckung kommt oben drauf, auf die Grundplatte."], [CP]),
    ("zh", ["这里有大齿轮、双层齿轮和小齿轮。", "先把小齿轮插到右边的轴上。"], [G3]),
    ("zh", ["大齿轮被我插到了左边的轴上"], [G1]),
    ("zh", ["把大齿轮插到左边的轴上然后把双层齿轮插到中间的轴上"], [G1, CG]),
    ("zh", ["中齿轮要跟双层齿轮啮合在一起。"], [G2]),
    ("zh", ["最后把盖子放在底座上。"], [CP]),
    ("zh", ["把大齿轮插到中间的轴上，哦不，是左边的轴。"], [G1]),
    # --- fourth batch: 'with' phrases, numbers, corrections across sentences, one phrase per sentence
    ("en", ["Slide the gear with two layers onto the middle shaft."], [CG]),
    ("en", ["Put gear number 3 on shaft number 3."], [G3]),
    ("en", ["Insert the large gear onto the middle shaft.", "No, sorry, the left shaft."], [G1]),
    ("en", ["The largest of the gears goes first, onto the left shaft."], [G1]),
    ("en", ["Put the small gear in its place on the right."], [G3]),
    ("en", ["Then the medium gear, which meshes with the double gear."], [G2]),
    ("en", ["We start with the compound gear on shaft two.", "Then the medium gear engages it."], [CG, G2]),
    ("en", ["Okay.", "Large gear.", "Left shaft.", "Small gear.", "Right shaft."], [G1, G3]),
    ("en", ["Place the cover plate onto the base plate to finish the assembly."], [CP]),
    ("de", ["Schiebe das Zahnrad mit zwei Ebenen auf die mittlere Welle."], [CG]),
    ("de", ["Das große Zahnrad auf die mittlere Welle.", "Nein, Moment, auf die linke Welle."], [G1]),
    ("de", ["Ich nehme jetzt das Zahnrad Nummer drei und stecke es auf Welle Nummer drei."], [G3]),
    ("de", ["Okay.", "Großes Zahnrad.", "Linke Welle.", "Deckplatte.", "Grundplatte."], [G1, CP]),
    ("de", ["Als nächstes kommt das mittlere Zahnrad dran, das greift in das Doppelzahnrad."], [G2]),
    ("zh", ["把大齿轮插到中间的轴上。", "不对，是左边的轴。"], [G1]),
    ("zh", ["把有两层的那个齿轮装到二号轴上。"], [CG]),
    ("zh", ["好。", "大齿轮。", "左边的轴。", "小齿轮。", "右边的轴。"], [G1, G3]),
    ("zh", ["中间那个大小的齿轮，跟双层齿轮咬合在一起。"], [G2]),
    # --- written numbers as recognisers write them
    ("en", ["Put the double gear on shaft2.", "Then the large gear onto the 1st shaft."], [CG, G1]),
    ("de", ["Das Doppelzahnrad auf die 2. Welle.", "Dann das kleine Zahnrad auf Welle 3. Fertig."], [CG, G3]),
    # --- two steps in one sentence, target first
    ("en", ["The left shaft gets the large gear, and the middle shaft gets the double one."], [G1, CG]),
    ("en", ["Onto the left shaft goes the big gear, onto the middle the double gear."], [G1, CG]),
    ("de", ["Auf die linke Welle kommt das große Zahnrad, auf die mittlere das Doppelzahnrad."], [G1, CG]),
    ("zh", ["左边的轴装大齿轮，中间的轴装双层齿轮。"], [G1, CG]),
    # --- a pronoun as the target: the part said before
    ("en", ["Insert the double gear onto the middle shaft.", "Then put the medium gear onto it."], [CG, G2]),
    ("zh", ["把双层齿轮插到中间的轴上。", "再把中齿轮放在它上面。"], [CG, G2]),
]
