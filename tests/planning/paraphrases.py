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
]
