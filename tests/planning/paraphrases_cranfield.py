"""Held-out narrations of the Cranfield pendulum assembly, text only, written apart from the narrated WAVs in
tests/data/narrations/cranfield: other synonyms, passive voice, pronouns across sentences, self-corrections,
counting and relative places ("the peg next to the shaft"), sizes, colours and speech-recognition-like
misspellings. Every expected order is feasible from the scene's initial state (the left spacer after the
separator; the front plate after the pendulum and both spacers).

Each case: (language, sentences, expected steps as (skill, part, target)).
"""

from __future__ import annotations

SEP, PEN, LSP, RSP, FRONT = (
    ("insert", "separator", "left_peg"),
    ("insert", "pendulum", "pendulum_shaft"),
    ("insert", "left_spacer", "left_peg"),
    ("insert", "right_spacer", "right_peg"),
    ("place", "front_plate", "back_plate"),
)

CASES: list[tuple[str, list[str], list[tuple[str, str, str]]]] = [
    # --- English
    ("en", ["The square washer is slipped over the left pin."], [SEP]),
    ("en", ["The swing arm gets mounted on the axle."], [PEN]),
    ("en", ["Pick up the brass bar.", "Hang it on the centre post so it can swing."], [PEN]),
    (
        "en",
        [
            "Grab the blue plate with the hole.",
            "Push it down the peg on the left.",
            "Now the stubby spacer, same peg, right on top of it.",
        ],
        [SEP, LSP],
    ),
    ("en", ["The tallest spacer belongs on the peg furthest to the right."], [RSP]),
    (
        "en",
        ["Put the higher sleeve on the peg next to the shaft, the right-hand one.", "The lever goes on the shaft."],
        [RSP, PEN],
    ),
    ("en", ["First the separator goes on the right peg, wait, no, on the left peg."], [SEP]),
    (
        "en",
        ["insert the seperator onto the left peck", "then the pendulam onto the pendulum chaft"],
        [SEP, PEN],
    ),
    ("en", ["ok the tall spaser on the rite peg"], [RSP]),
    (
        "en",
        [
            "Washer on peg one.",
            "Spacer one on peg one.",
            "Spacer two on peg two.",
            "Pendulum on the shaft.",
            "Faceplate on the back plate.",
        ],
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    (
        "en",
        [
            "The pendulum was put on its axle first.",
            "The right spacer was then fitted to the right peg.",
            "After that the blue washer was pressed onto the left peg.",
            "The small spacer followed on top of the washer.",
            "The lid was finally closed over the whole thing.",
        ],
        [PEN, RSP, SEP, LSP, FRONT],
    ),
    ("en", ["The separator sits on the left peg now.", "Looks straight, good."], [SEP]),
    (
        "en",
        ["I'm putting the longer of the two spacers onto the second peg.", "Hmm, it's a tight fit but it's in."],
        [RSP],
    ),
    (
        "en",
        ["Take the shorter spacer.", "No, the washer first.", "Put the washer on the left peg.", "Now the short one."],
        [SEP, LSP],
    ),
    ("en", ["Lower the gold-coloured lever over the pivot between the pegs."], [PEN]),
    (
        "en",
        [
            "Let's start with the blue one on the left peg.",
            "Then the bigger spacer on the other peg.",
            "The pendulum onto the middle shaft.",
            "The little spacer on the left, above the blue one.",
            "Close it up with the front faceplate.",
        ],
        [SEP, RSP, PEN, LSP, FRONT],
    ),
    ("en", ["so um the swinging arm goes on the middle axel", "yeah that one's done"], [PEN]),
    # --- German
    ("de", ["Die blaue Scheibe wird auf den linken Zapfen gesteckt."], [SEP]),
    ("de", ["Nimm den Messinghebel.", "Steck ihn auf die mittlere Achse."], [PEN]),
    ("de", ["Der hohe Abstandshalter kommt auf den Stift ganz rechts."], [RSP]),
    (
        "de",
        ["Erst die Unterlegscheibe auf den linken Bolzen.", "Dann das kurze Distanzstück obendrauf."],
        [SEP, LSP],
    ),
    ("de", ["Ich setze die Trennscheibe auf den rechten Stift, ach nein, auf den linken."], [SEP]),
    ("de", ["Das Pendel wurde auf die Pendelachse geschoben."], [PEN]),
    ("de", ["Das längere Distanzstück steckt man auf den zweiten Stift von links."], [RSP]),
    (
        "de",
        [
            "Scheibe auf Stift eins.",
            "Kleiner Abstandshalter auf Stift eins.",
            "Großer Abstandshalter auf Stift zwei.",
            "Pendel auf die Welle.",
            "Deckel auf die Grundplatte.",
        ],
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    ("de", ["das pendl auf die welle in der mite", "passt"], [PEN]),
    (
        "de",
        ["Die Distanz Scheibe auf den linken Stift.", "Der rechte Abstandhalter auf den rechten Stift."],
        [SEP, RSP],
    ),
    (
        "de",
        [
            "Zuerst habe ich den Hebel auf die Achse gesteckt.",
            "Dann kam die blaue Scheibe auf den linken Stift.",
            "Darauf habe ich die niedrige Hülse gesetzt.",
            "Danach die hohe Hülse auf den rechten Stift.",
            "Und zum Schluss die Abdeckplatte drauf.",
        ],
        [PEN, SEP, LSP, RSP, FRONT],
    ),
    ("de", ["Den größeren Abstandshalter, den stecke ich auf den Stift neben der Welle, rechts."], [RSP]),
    ("de", ["Die Scheibe sitzt jetzt auf dem linken Stift.", "Gut."], [SEP]),
    (
        "de",
        ["Jetzt den Schwenkarm nehmen.", "Der kommt auf die Welle zwischen den beiden Stiften."],
        [PEN],
    ),
    (
        "de",
        ["Zuerst das kurze Distanzstück, nein, erst die Scheibe auf den linken Stift.", "Dann das kurze Stück."],
        [SEP, LSP],
    ),
    (
        "de",
        ["Der rechte Abstandshalter wird auf Stift zwei montiert.", "Anschließend wird das Pendel aufgesetzt."],
        [RSP, PEN],
    ),
    # --- Chinese (Mandarin)
    ("zh", ["把蓝色的方垫片套进左边那根销子。"], [SEP]),
    ("zh", ["拿起那根铜色的杆子。", "把它挂到中间的轴上。"], [PEN]),
    ("zh", ["高的那个垫块装到最右边的销上。"], [RSP]),
    ("zh", ["先把垫片放到左边的销上。", "再把矮的垫块压在它上面。"], [SEP, LSP]),
    ("zh", ["隔片放到右销上，不对，放到左销上。"], [SEP]),
    ("zh", ["摆杆被装到了摆轴上。"], [PEN]),
    ("zh", ["把长一点的垫块套到从左数第二个销子上。"], [RSP]),
    (
        "zh",
        ["隔片装左销。", "左垫块装左销。", "右垫块装右销。", "摆锤装轴。", "面板放底板上。"],
        [SEP, LSP, RSP, PEN, FRONT],
    ),
    ("zh", ["把摆感插到中间的周上"], [PEN]),
    ("zh", ["把格片套到左边的消上", "然后把右边的垫快套到右边的消上"], [SEP, RSP]),
    (
        "zh",
        [
            "我先把摆杆装到了轴上。",
            "接着把蓝色垫片套在左边的销上。",
            "然后把短垫块叠在垫片上面。",
            "再把高垫块放到右边的销上。",
            "最后把盖板盖上去。",
        ],
        [PEN, SEP, LSP, RSP, FRONT],
    ),
    ("zh", ["把大一点的垫块放到轴旁边右侧的那个销上。"], [RSP]),
    ("zh", ["垫片现在已经在左边的销子上了。", "很好。"], [SEP]),
    ("zh", ["摆臂要装在两个销子中间的那根轴上。"], [PEN]),
    ("zh", ["先放小垫块，哦不对，先把隔片放到左销上。", "然后再放小垫块。"], [SEP, LSP]),
    ("zh", ["右边的垫块套到二号销上。", "之后把摆锤挂上去。"], [RSP, PEN]),
]
