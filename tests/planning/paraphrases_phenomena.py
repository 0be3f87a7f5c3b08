"""A second held-out set, written for issue 14 and unlike ../shared/narrations: conversational
narrations in English, German and Chinese, grouped by the language phenomenon each one exercises.

- ``remark``: talk that is no step — checks, turning a gear to test the mesh, hesitation,
  "that's it", off-task remarks (some naming parts, one naming a step the scene forbids);
- ``state``: results said as states ("now the small gear sits on the right shaft", "with that the
  plate is in place");
- ``before``: steps told out of order ("before that", "vorher", "在那之前", "before the cover goes on");
- ``correction``: self-corrections ("no wait, the middle shaft", "Quatsch, das große", "不对，是…");
- ``counting``: ordinals and relative positions ("the second shaft from the left", "the last
  shaft", "the shaft next to the big gear", "the one between the other two", "剩下的那根轴").

Each case: (phenomenon, language, sentences, the performed steps as (skill, part, target)). The
ground truth only scores; no rule of the parser was written from these sentences.
"""

from __future__ import annotations

from tests.planning.paraphrases import CG, CP, G1, G2, G3

PHENOMENA = ("remark", "state", "before", "correction", "counting")

Case = tuple[str, str, list[str], list[tuple[str, str, str]]]

CASES: list[Case] = [
    # ------------------------------------------------------------------ English
    (
        "remark",
        "en",
        [
            "Right, so the big gear comes first, and I'm sliding it down the left shaft.",
            "Hang on, my phone is buzzing.",
            "Sorry about that, where was I?",
            "Oh yes, the compound gear, it drops over the middle shaft.",
            "I give it a little spin to make sure it turns freely.",
        ],
        [G1, CG],
    ),
    (
        "remark",
        "en",
        [
            "The double gear gets pushed over the centre shaft.",
            "Then the medium gear is meshed with it.",
            "Now I'm turning the medium gear a bit to test the mesh with the double gear.",
            "Feels smooth.",
            "And that's it.",
        ],
        [CG, G2],
    ),
    (
        "remark",
        "en",
        [
            "A common mistake is to put the big gear on the middle shaft, so watch out.",
            "The big gear belongs on the left shaft.",
            "Um, let me think for a second.",
            "Yes, the tiny gear now, onto the right shaft.",
            "Done, thanks for watching.",
        ],
        [G1, G3],
    ),
    (
        "state",
        "en",
        [
            "The small gear first.",
            "There, now the small gear sits on the right shaft.",
            "Next the big one, and now the big gear is on the left shaft as well.",
            "I lower the lid, and with that the plate is in place.",
        ],
        [G3, G1, CP],
    ),
    (
        "state",
        "en",
        [
            "Now the double gear is sitting on the middle shaft.",
            "The medium gear is meshed with the double gear now.",
            "And the cover plate is resting on the base plate.",
        ],
        [CG, G2, CP],
    ),
    (
        "state",
        "en",
        [
            "Okay, the large gear is on the left shaft.",
            "The little gear has ended up on the right shaft.",
            "And with that the plate is in place.",
        ],
        [G1, G3, CP],
    ),
    (
        "before",
        "en",
        [
            "The medium gear goes onto the double gear.",
            "Before that, of course, the double gear had to go on the middle shaft.",
            "Then the little gear on the right shaft.",
        ],
        [CG, G2, G3],
    ),
    (
        "before",
        "en",
        [
            "I put the cover plate on the base plate.",
            "But before that I slid the small gear onto the right shaft.",
            "And before that, the large gear onto the left shaft.",
        ],
        [G1, G3, CP],
    ),
    (
        "before",
        "en",
        [
            "Before the cover goes on, the small gear has to sit on the right shaft.",
            "So I push it down the right shaft.",
            "Now the cover plate goes onto the base plate.",
        ],
        [G3, CP],
    ),
    (
        "before",
        "en",
        ["Next I mesh the medium gear with the compound gear, but first the compound gear goes onto the middle shaft."],
        [CG, G2],
    ),
    (
        "correction",
        "en",
        [
            "I'm putting the double gear on the left shaft, no wait, the middle shaft.",
            "And the medium gear meshes with it.",
        ],
        [CG, G2],
    ),
    ("correction", "en", ["Take the small gear, um, no, the large one, and push it onto the left shaft."], [G1]),
    (
        "correction",
        "en",
        [
            "The tiny gear goes on the middle shaft.",
            "Hmm, no, that's wrong, on the right shaft of course.",
            "Then the lid on the base.",
        ],
        [G3, CP],
    ),
    ("correction", "en", ["Slide the big gear onto shaft two, er, make that shaft one."], [G1]),
    (
        "counting",
        "en",
        [
            "The big gear goes on the first shaft from the left.",
            "The double gear goes on the second shaft from the left.",
            "The small gear on the last shaft.",
        ],
        [G1, CG, G3],
    ),
    (
        "counting",
        "en",
        [
            "The small gear goes on the first shaft from the right.",
            "Then the big gear onto the third shaft from the right.",
        ],
        [G3, G1],
    ),
    (
        "counting",
        "en",
        [
            "The large gear goes on the left shaft.",
            "The double gear goes on the shaft next to the big gear.",
            "The small gear takes the remaining shaft.",
            "Last of all, the cover.",
        ],
        [G1, CG, G3, CP],
    ),
    (
        "counting",
        "en",
        [
            "The compound gear sits on the one in the middle.",
            "The medium gear meshes with it.",
            "The last one, the cover plate, rests on the base plate.",
        ],
        [CG, G2, CP],
    ),
    (
        "counting",
        "en",
        [
            "The small gear goes on the shaft to the right of the middle one.",
            "The big gear goes on the shaft to the left of the middle one.",
        ],
        [G3, G1],
    ),
    # ------------------------------------------------------------------ German
    (
        "remark",
        "de",
        [
            "So, als Erstes das große Zahnrad, das schiebe ich auf die linke Welle.",
            "Moment, da klingelt gerade mein Telefon.",
            "Weiter geht's.",
            "Das Doppelzahnrad kommt auf die mittlere Welle.",
            "Ich drehe es kurz, um zu sehen, ob es frei läuft.",
        ],
        [G1, CG],
    ),
    (
        "remark",
        "de",
        [
            "Das Doppelzahnrad wird auf die mittlere Welle gesteckt.",
            "Das mittlere Zahnrad greift jetzt in das Doppelzahnrad.",
            "Ich drehe das mittlere Zahnrad, um den Eingriff mit dem Doppelzahnrad zu testen.",
            "Läuft rund.",
            "Das war's.",
        ],
        [CG, G2],
    ),
    (
        "remark",
        "de",
        [
            "Mein Kollege legt das große Zahnrad immer auf die Grundplatte, das ist aber falsch.",
            "Das große Zahnrad gehört auf die linke Welle.",
            "Ähm, mal überlegen.",
            "Ach ja, das kleine Zahnrad auf die rechte Welle.",
            "Fertig, danke fürs Zuschauen.",
        ],
        [G1, G3],
    ),
    (
        "state",
        "de",
        [
            "Jetzt sitzt das kleine Zahnrad auf der rechten Welle.",
            "Das große Zahnrad steckt nun auf der linken Welle.",
            "Damit ist die Deckplatte an ihrem Platz.",
        ],
        [G3, G1, CP],
    ),
    (
        "state",
        "de",
        [
            "Das Doppelzahnrad ist jetzt auf der mittleren Welle.",
            "Und das mittelgroße Zahnrad ist mit dem Doppelzahnrad im Eingriff.",
            "Zum Schluss liegt der Deckel auf der Grundplatte.",
        ],
        [CG, G2, CP],
    ),
    (
        "state",
        "de",
        [
            "Ich nehme das große Zahnrad, und schon sitzt es auf der linken Welle.",
            "Das kleine Rad ist jetzt rechts drauf.",
            "Die Platte ist drauf, und damit ist alles fertig.",
        ],
        [G1, G3, CP],
    ),
    (
        "before",
        "de",
        [
            "Das mittelgroße Zahnrad kommt auf das Doppelzahnrad.",
            "Vorher muss natürlich das Doppelzahnrad auf die mittlere Welle.",
            "Danach das kleine Zahnrad auf die rechte Welle.",
        ],
        [CG, G2, G3],
    ),
    (
        "before",
        "de",
        [
            "Ich lege die Deckplatte auf die Grundplatte.",
            "Davor habe ich das kleine Zahnrad auf die rechte Welle geschoben.",
            "Und noch davor das große Zahnrad auf die linke Welle.",
        ],
        [G1, G3, CP],
    ),
    (
        "before",
        "de",
        [
            "Bevor der Deckel draufkommt, muss das kleine Zahnrad auf die rechte Welle.",
            "Also stecke ich es auf die rechte Welle.",
            "Jetzt kommt die Deckplatte auf die Grundplatte.",
        ],
        [G3, CP],
    ),
    (
        "correction",
        "de",
        [
            "Ich stecke das Doppelzahnrad auf die linke Welle, äh nein, auf die mittlere.",
            "Und das mittlere Zahnrad greift darin ein.",
        ],
        [CG, G2],
    ),
    ("correction", "de", ["Nimm das kleine Zahnrad, Quatsch, das große, und schieb es auf die linke Welle."], [G1]),
    (
        "correction",
        "de",
        [
            "Das kleine Zahnrad kommt auf die mittlere Welle.",
            "Nein, Moment, das ist falsch, natürlich auf die rechte Welle.",
            "Dann der Deckel auf die Grundplatte.",
        ],
        [G3, CP],
    ),
    (
        "counting",
        "de",
        [
            "Das große Zahnrad kommt auf die erste Welle von links.",
            "Das Doppelzahnrad auf die zweite Welle von links.",
            "Das kleine Zahnrad auf die letzte Welle.",
        ],
        [G1, CG, G3],
    ),
    (
        "counting",
        "de",
        [
            "Das kleine Zahnrad kommt auf die erste Welle von rechts.",
            "Dann das große Zahnrad auf die dritte Welle von rechts.",
        ],
        [G3, G1],
    ),
    (
        "counting",
        "de",
        [
            "Das große Zahnrad kommt auf die linke Welle.",
            "Das Doppelzahnrad kommt auf die Welle neben dem großen Zahnrad.",
            "Das kleine Zahnrad kommt auf die übrige Welle.",
            "Als Letztes der Deckel.",
        ],
        [G1, CG, G3, CP],
    ),
    (
        "counting",
        "de",
        [
            "Das Doppelzahnrad kommt auf die Welle zwischen den beiden anderen.",
            "Das mittlere Zahnrad greift in das Doppelzahnrad.",
            "Das letzte Teil, die Deckplatte, liegt auf der Grundplatte.",
        ],
        [CG, G2, CP],
    ),
    (
        "counting",
        "de",
        [
            "Das kleine Zahnrad kommt auf die Welle rechts neben der mittleren.",
            "Das große Zahnrad kommt auf die Welle links neben der mittleren.",
        ],
        [G3, G1],
    ),
    # ------------------------------------------------------------------ Chinese
    (
        "remark",
        "zh",
        [
            "好，先来大齿轮，我把它推到左边的轴上。",
            "等一下，我的电话响了。",
            "好，继续。",
            "双层齿轮套到中间的轴上。",
            "我转一转，看看转得顺不顺。",
        ],
        [G1, CG],
    ),
    (
        "remark",
        "zh",
        [
            "双层齿轮装进中间那根轴。",
            "中号齿轮跟它啮合。",
            "我用手转一下中号齿轮，试试它和双层齿轮啮合得好不好。",
            "很顺。",
            "就这样。",
        ],
        [CG, G2],
    ),
    (
        "remark",
        "zh",
        [
            "很多人会把大齿轮放到中间的轴上，这是错的。",
            "大齿轮应该装在左边的轴上。",
            "嗯……让我想想。",
            "对了，小齿轮插到右边的轴上。",
            "完成了，谢谢观看。",
        ],
        [G1, G3],
    ),
    (
        "state",
        "zh",
        ["现在小齿轮已经在右边的轴上了。", "大齿轮也套在左边的轴上了。", "这样盖板就到位了。"],
        [G3, G1, CP],
    ),
    (
        "state",
        "zh",
        ["双层齿轮现在在中间的轴上。", "中号齿轮和双层齿轮已经咬合在一起了。", "盖板现在盖在底板上。"],
        [CG, G2, CP],
    ),
    (
        "state",
        "zh",
        ["我拿起大齿轮，它就落在左边的轴上了。", "小齿轮现在在右轴上。", "盖子盖好了，全部完成。"],
        [G1, G3, CP],
    ),
    (
        "before",
        "zh",
        [
            "中号齿轮放到双层齿轮上。",
            "在那之前，当然要先把双层齿轮插到中间的轴上。",
            "之后把小齿轮插到右边的轴上。",
        ],
        [CG, G2, G3],
    ),
    (
        "before",
        "zh",
        ["我把盖板放到底板上。", "在那之前，我把小齿轮插到了右边的轴上。", "再之前，大齿轮插到了左边的轴上。"],
        [G1, G3, CP],
    ),
    (
        "before",
        "zh",
        ["在盖上盖板之前，小齿轮要先插到右边的轴上。", "所以我把它插到右边的轴上。", "现在把盖板放到底板上。"],
        [G3, CP],
    ),
    ("correction", "zh", ["我把双层齿轮装到左边的轴上，哦不对，是中间的轴。", "然后中号齿轮和它啮合。"], [CG, G2]),
    ("correction", "zh", ["拿小齿轮，呃，不是，拿大齿轮，推到左边的轴上。"], [G1]),
    (
        "correction",
        "zh",
        ["小齿轮插到中间的轴上。", "不对不对，说错了，应该是右边的轴。", "然后盖板放到底板上。"],
        [G3, CP],
    ),
    (
        "counting",
        "zh",
        ["大齿轮装到从左数第一根轴上。", "双层齿轮装到从左数第二根轴上。", "小齿轮装到最后一根轴上。"],
        [G1, CG, G3],
    ),
    ("counting", "zh", ["小齿轮插到从右边数第一根轴上。", "大齿轮插到从右边数第三根轴上。"], [G3, G1]),
    (
        "counting",
        "zh",
        [
            "大齿轮装到左边的轴上。",
            "双层齿轮装到大齿轮旁边的那根轴上。",
            "小齿轮装到剩下的那根轴上。",
            "最后是盖板。",
        ],
        [G1, CG, G3, CP],
    ),
    (
        "counting",
        "zh",
        ["双层齿轮装到另外两根轴中间的那根上。", "中号齿轮和它啮合。", "最后一个零件，盖板，放到底板上。"],
        [CG, G2, CP],
    ),
    ("counting", "zh", ["小齿轮插到中间那根轴右边的轴上。", "大齿轮插到中间那根轴左边的轴上。"], [G3, G1]),
]

CASES += [
    # ------------------------------------------------------------------ second batch, other words
    (
        "remark",
        "en",
        [
            "Let's see what we've got here.",
            "I'll start with the big one and slide it onto the left shaft.",
            "Whoops, almost dropped it.",
            "The small one goes on the right shaft.",
            "Quick test: I rotate the small gear and it turns nicely.",
            "That's all there is to it.",
        ],
        [G1, G3],
    ),
    (
        "remark",
        "en",
        [
            "First the double gear goes on the middle shaft.",
            "You can hear it click into place.",
            "Then I'm meshing the medium gear with it.",
            "Let me double check that the medium gear is really meshed with the double gear.",
            "Yep.",
        ],
        [CG, G2],
    ),
    (
        "remark",
        "en",
        [
            "I never put the big gear on the middle shaft, it doesn't fit there.",
            "It goes on the left one.",
            "Then the cover on top and we're done.",
        ],
        [G1, CP],
    ),
    (
        "state",
        "en",
        [
            "So the big gear is sitting on the left shaft now.",
            "And the double gear is already on the middle one.",
            "The medium gear is now in mesh with the double gear.",
            "Cover's on.",
        ],
        [G1, CG, G2, CP],
    ),
    (
        "state",
        "en",
        ["Done with the small gear, it's on the right shaft.", "The lid is on the base plate now."],
        [G3, CP],
    ),
    (
        "before",
        "en",
        [
            "Now the small gear onto the right shaft.",
            "Oh, I forgot to say, before that the big gear went onto the left shaft.",
        ],
        [G1, G3],
    ),
    (
        "correction",
        "en",
        [
            "The double gear is on the middle shaft.",
            "The medium gear meshes with the big gear, uh, I mean with the double gear.",
        ],
        [CG, G2],
    ),
    ("correction", "en", ["Small gear on the left — no — on the right shaft."], [G3]),
    ("counting", "en", ["The small gear goes onto the shaft furthest to the right."], [G3]),
    ("counting", "en", ["The big gear: first shaft, counting from the left."], [G1]),
    (
        "counting",
        "en",
        ["Put the big gear on the leftmost shaft.", "Then the double gear on the shaft right next to it."],
        [G1, CG],
    ),
    (
        "remark",
        "de",
        [
            "Na dann, fangen wir mal an.",
            "Hoppla, das große Zahnrad ist mir fast runtergefallen.",
            "So, jetzt schiebe ich es auf die linke Welle.",
            "Kurzer Test, ich drehe es ein bisschen, läuft.",
            "Das war's auch schon.",
        ],
        [G1],
    ),
    (
        "state",
        "de",
        [
            "Das Doppelzahnrad steckt jetzt auf der mittleren Welle.",
            "Das mittelgroße Zahnrad ist mit dem Doppelzahnrad verzahnt.",
            "Und der Deckel liegt jetzt oben drauf.",
        ],
        [CG, G2, CP],
    ),
    (
        "before",
        "de",
        [
            "Das kleine Zahnrad stecke ich jetzt auf die rechte Welle.",
            "Zuvor habe ich schon das große Zahnrad auf die linke Welle gesteckt.",
        ],
        [G1, G3],
    ),
    ("correction", "de", ["Das große Zahnrad kommt auf die rechte, ähm, nein, auf die linke Welle."], [G1]),
    (
        "correction",
        "de",
        [
            "Das Doppelzahnrad sitzt schon auf der mittleren Welle.",
            "Jetzt das kleine Zahnrad, ach nein, das mittelgroße, das greift ins Doppelzahnrad.",
        ],
        [CG, G2],
    ),
    ("counting", "de", ["Das Doppelzahnrad kommt auf die mittlere der drei Wellen."], [CG]),
    ("counting", "de", ["Das kleine Zahnrad gehört ganz nach rechts."], [G3]),
    (
        "counting",
        "de",
        ["Das große Zahnrad kommt ganz nach links.", "Das Doppelzahnrad kommt auf die Welle direkt daneben."],
        [G1, CG],
    ),
    (
        "remark",
        "zh",
        ["先说一下，这套齿轮是我自己做的。", "好，大齿轮套到左边的轴上。", "差点掉了，还好。", "搞定。"],
        [G1],
    ),
    (
        "state",
        "zh",
        ["现在大齿轮在左边的轴上了。", "双层齿轮也已经在中间的轴上。", "中号齿轮跟双层齿轮咬合好了。"],
        [G1, CG, G2],
    ),
    ("before", "zh", ["我把中齿轮和双层齿轮啮合好了。", "之前我已经把双层齿轮装在中间的轴上了。"], [CG, G2]),
    ("before", "zh", ["盖上盖板以前，先把小齿轮套到右边的轴上。", "然后盖板放到底板上。"], [G3, CP]),
    ("correction", "zh", ["把大齿轮装到右边，啊不是，左边的轴上。"], [G1]),
    (
        "correction",
        "zh",
        ["先放双层齿轮到中间的轴上。", "接着是小齿轮，哦，说错了，是中齿轮，跟双层齿轮啮合。"],
        [CG, G2],
    ),
    ("counting", "zh", ["小齿轮放在最靠右的那根轴上。"], [G3]),
    ("counting", "zh", ["双层齿轮放在三根轴中间那根上。"], [CG]),
    ("counting", "zh", ["大齿轮放在左数第一根轴上。", "双层齿轮放在它旁边的轴上。"], [G1, CG]),
]

CASES += [
    # ------------------------------------------------------------------ third batch: longer, mixed, spontaneous
    (
        "remark",
        "en",
        [
            "Alright folks, today we're assembling this little gearbox.",
            "I grab the biggest gear, and it goes down on the shaft on the left.",
            "Perfect, that's seated.",
            "Next, the double-layered gear on the center shaft. Hmm, it's a bit tight. There we go.",
            "Now the medium gear has to mesh with the double gear, so I lower it on top.",
            "Let me spin it. Yup, the teeth engage.",
            "Finally the cover plate sits on top of the base plate.",
        ],
        [G1, CG, G2, CP],
    ),
    (
        "correction",
        "en",
        [
            "So the small gear, where does it go?",
            "Right, the rightmost shaft.",
            "Then the large gear, which belongs on the leftmost shaft.",
            "Oops, wrong shaft, I meant the left one, not the middle one.",
        ],
        [G3, G1],
    ),
    (
        "remark",
        "en",
        [
            "Okay the cover goes on last, so first I need the gears.",
            "Big gear onto shaft one.",
            "Small gear onto shaft three.",
            "And now the cover plate, done.",
        ],
        [G1, G3, CP],
    ),
    (
        "before",
        "en",
        [
            "I'll mesh the medium gear with the double gear in a second.",
            "But first the double gear has to go on the middle shaft.",
            "Okay, it's on.",
            "Now the medium gear, meshed with the double gear.",
        ],
        [CG, G2],
    ),
    (
        "correction",
        "en",
        [
            "The gear with two layers, I'm pushing it onto the middle post.",
            "Wait, no, I have to put the big one on first. Let me take it off again.",
            "Big one onto the left post.",
            "Now the two-layer gear onto the middle post.",
        ],
        [G1, CG],
    ),
    (
        "counting",
        "en",
        [
            "Put the big gear on the shaft at the far left.",
            "Then the small gear on the shaft at the far right.",
            "And the double gear on the one in between.",
        ],
        [G1, G3, CG],
    ),
    (
        "counting",
        "en",
        [
            "Second shaft from the right gets the compound gear.",
            "The medium gear goes on top of the compound gear.",
            "The cover is the last piece.",
        ],
        [CG, G2, CP],
    ),
    (
        "remark",
        "en",
        ["Is the small gear on already? No, not yet.", "So I'll do that now: small gear, right shaft."],
        [G3],
    ),
    (
        "remark",
        "en",
        [
            "The double gear slides onto the middle shaft.",
            "Then the medium gear meshes with the double gear.",
            "Turning the medium gear now to check it meshes properly.",
            "Let me make sure the big gear is all the way down.",
            "That's it, we're done.",
        ],
        [CG, G2],
    ),
    (
        "remark",
        "en",
        [
            "Um, hmm, okay, uh, the small one, I think, goes on the right.",
            "My cat just walked across the table.",
            "The big one goes on the left.",
        ],
        [G3, G1],
    ),
    (
        "state",
        "en",
        ["The middle shaft now holds the double gear.", "With that, the cover plate is in place on the base plate."],
        [CG, CP],
    ),
    (
        "state",
        "en",
        ["The big gear is in place on the left shaft.", "The small gear is in place on the right shaft."],
        [G1, G3],
    ),
    ("before", "en", ["Having put the double gear on the middle shaft, I now mesh the medium gear with it."], [CG, G2]),
    (
        "before",
        "en",
        ["I put the medium gear on the double gear, after putting the double gear on the middle shaft, of course."],
        [CG, G2],
    ),
    (
        "correction",
        "en",
        ["The double gear goes on the left shaft.", "No wait, not the left shaft, the middle shaft."],
        [CG],
    ),
    ("correction", "en", ["Scratch that, the double gear goes on the middle shaft."], [CG]),
    (
        "counting",
        "en",
        ["The third gear goes onto the right shaft.", "The last one, the big gear, goes onto the left shaft."],
        [G3, G1],
    ),
    (
        "counting",
        "en",
        [
            "The shaft between the other two gets the double gear.",
            "The leftmost shaft takes the big one, the rightmost the small one.",
        ],
        [CG, G1, G3],
    ),
    ("counting", "en", ["The small gear goes on the shaft next to the middle one, the one on the right."], [G3]),
    ("correction", "en", ["Grab the small one, the smallest, and press it down on shaft three."], [G3]),
    ("remark", "en", ["What I'm doing now is placing the big gear onto the left shaft."], [G1]),
    (
        "remark",
        "en",
        ["The big gear goes on the left shaft.", "The cover plate? That goes on the base plate at the very end."],
        [G1, CP],
    ),
    (
        "state",
        "en",
        [
            "The big gear goes on the left shaft.",
            "Okay so that's the big gear done.",
            "There's the double gear on the middle shaft now.",
        ],
        [G1, CG],
    ),
    ("remark", "en", ["First I'll do the small gear, then I'll do the big gear."], [G3, G1]),
    ("state", "en", ["Right shaft: small gear.", "Left shaft: big gear."], [G3, G1]),
    (
        "state",
        "en",
        [
            "The double gear is on the middle shaft.",
            "Put the middle-sized gear on the double gear so they mesh.",
            "And lastly, the cover, which rests on the base plate.",
        ],
        [CG, G2, CP],
    ),
    (
        "remark",
        "en",
        [
            "I slide the big gear on the left shaft and check that it turns.",
            "The small gear goes on the right shaft, make sure it's all the way down.",
        ],
        [G1, G3],
    ),
    ("correction", "en", ["Now, the double gear. I'm not putting it on the left shaft, it goes in the middle."], [CG]),
    (
        "counting",
        "en",
        ["The big gear goes on the left shaft.", "Next to it, on the middle shaft, the double gear."],
        [G1, CG],
    ),
    (
        "remark",
        "de",
        [
            "Hallo zusammen, heute bauen wir das Getriebe zusammen.",
            "Zuerst das große Zahnrad, das kommt auf die Welle ganz links.",
            "So, das hält.",
            "Dann das Doppelzahnrad auf die Welle in der Mitte.",
            "Jetzt kommt das mittlere Zahnrad obendrauf, es muss in das Doppelzahnrad eingreifen.",
            "Ich drehe mal, ja, greift.",
            "Zum Schluss die Deckplatte drauf.",
        ],
        [G1, CG, G2, CP],
    ),
    (
        "correction",
        "de",
        [
            "Das kleine Zahnrad, wo kommt das hin?",
            "Ach ja, auf die rechte Welle.",
            "Dann das große auf die linke, äh, nein, das ist die mittlere, also auf die ganz linke.",
        ],
        [G3, G1],
    ),
    (
        "before",
        "de",
        [
            "Bevor ich das mittlere Zahnrad aufsetze, muss das Doppelzahnrad auf die mittlere Welle.",
            "Also zuerst das Doppelzahnrad auf die mittlere Welle.",
            "Dann das mittlere Zahnrad mit dem Doppelzahnrad verzahnen.",
        ],
        [CG, G2],
    ),
    (
        "counting",
        "de",
        [
            "Die zweite Welle von rechts bekommt das Doppelzahnrad.",
            "Das mittelgroße Zahnrad kommt oben auf das Doppelzahnrad.",
            "Der Deckel ist das letzte Teil.",
        ],
        [CG, G2, CP],
    ),
    (
        "counting",
        "de",
        [
            "Das große Zahnrad kommt auf die linke Welle.",
            "Das kleine kommt auf die Welle, die am weitesten rechts ist.",
        ],
        [G1, G3],
    ),
    (
        "before",
        "de",
        [
            "Ich lege jetzt den Deckel auf.",
            "Halt, vorher fehlt noch das kleine Zahnrad auf der rechten Welle.",
            "So, jetzt sitzt das kleine Zahnrad.",
            "Und jetzt der Deckel.",
        ],
        [G3, CP],
    ),
    (
        "remark",
        "de",
        [
            "Das Doppelzahnrad kommt auf die mittlere Welle.",
            "Das mittlere Zahnrad greift in das Doppelzahnrad.",
            "Ich drehe das mittlere Zahnrad, um zu prüfen, ob es richtig greift.",
        ],
        [CG, G2],
    ),
    (
        "remark",
        "de",
        ["Äh, ja, also, das kleine, glaube ich, auf die rechte.", "Mein Hund bellt gerade.", "So, das war's, fertig."],
        [G3],
    ),
    (
        "state",
        "de",
        ["Jetzt hält die mittlere Welle das Doppelzahnrad.", "Damit ist die Deckplatte auf der Grundplatte."],
        [CG, CP],
    ),
    ("state", "de", ["Das große Zahnrad ist jetzt auf der linken Welle drauf."], [G1]),
    (
        "before",
        "de",
        ["Nachdem das Doppelzahnrad auf der mittleren Welle sitzt, setze ich das mittlere Zahnrad darauf."],
        [CG, G2],
    ),
    (
        "before",
        "de",
        [
            "Ich setze das mittlere Zahnrad auf das Doppelzahnrad, "
            "nachdem ich das Doppelzahnrad auf die mittlere Welle gesteckt habe."
        ],
        [CG, G2],
    ),
    (
        "correction",
        "de",
        ["Das Doppelzahnrad kommt auf die linke Welle.", "Nein, warte, nicht die linke Welle, sondern die mittlere."],
        [CG],
    ),
    (
        "counting",
        "de",
        [
            "Das dritte Zahnrad kommt auf die rechte Welle.",
            "Das letzte Teil ist der Deckel, der kommt auf die Grundplatte.",
        ],
        [G3, CP],
    ),
    ("counting", "de", ["Die Welle zwischen den anderen beiden bekommt das Doppelzahnrad."], [CG]),
    ("remark", "de", ["Was ich jetzt mache: das große Zahnrad auf die linke Welle."], [G1]),
    (
        "remark",
        "de",
        [
            "Das große Zahnrad kommt auf die linke Welle.",
            "Die Deckplatte? Die kommt ganz zum Schluss auf die Grundplatte.",
        ],
        [G1, CP],
    ),
    ("state", "de", ["Rechte Welle: kleines Zahnrad.", "Linke Welle: großes Zahnrad."], [G3, G1]),
    (
        "state",
        "de",
        [
            "Das Doppelzahnrad sitzt auf der mittleren Welle.",
            "Das mittelgroße Zahnrad setze ich auf das Doppelzahnrad, damit sie ineinandergreifen.",
            "Und zuletzt der Deckel, der auf der Grundplatte liegt.",
        ],
        [CG, G2, CP],
    ),
    ("remark", "de", ["Erst das kleine, dann das große Zahnrad."], [G3, G1]),
    ("remark", "de", ["Ich schiebe das große Zahnrad auf die linke Welle und prüfe, ob es sich dreht."], [G1]),
    ("correction", "de", ["Das Doppelzahnrad stecke ich nicht auf die linke Welle, sondern auf die mittlere."], [CG]),
    (
        "counting",
        "de",
        ["Das große Zahnrad kommt auf die linke Welle.", "Daneben, auf die mittlere Welle, das Doppelzahnrad."],
        [G1, CG],
    ),
    (
        "remark",
        "zh",
        [
            "大家好，今天我们来装这个齿轮箱。",
            "先拿最大的齿轮，放到最左边的轴上。",
            "好，装好了。",
            "然后是双层齿轮，装到中间的轴上，有点紧，好了。",
            "中号齿轮要和双层齿轮啮合，我把它放上去。",
            "转一转，嗯，咬合了。",
            "最后把盖板盖到底板上。",
        ],
        [G1, CG, G2, CP],
    ),
    (
        "correction",
        "zh",
        ["小齿轮装哪里呢？", "对，右边的轴。", "然后大齿轮装到左边，哦不，那是中间的，装到最左边的轴上。"],
        [G3, G1],
    ),
    (
        "before",
        "zh",
        ["在装中号齿轮之前，要先把双层齿轮装到中间的轴上。", "所以先装双层齿轮。", "然后中号齿轮和双层齿轮啮合。"],
        [CG, G2],
    ),
    (
        "counting",
        "zh",
        ["右数第二根轴装双层齿轮。", "中号齿轮放在双层齿轮上面。", "盖板是最后一个零件。"],
        [CG, G2, CP],
    ),
    (
        "before",
        "zh",
        ["我现在把盖板盖上。", "等一下，之前还要把小齿轮插到右边的轴上。", "好，小齿轮插好了。", "现在盖上盖板。"],
        [G3, CP],
    ),
    ("counting", "zh", ["大齿轮插到左边的轴上。", "小齿轮插到离大齿轮最远的那根轴上。"], [G1, G3]),
    (
        "remark",
        "zh",
        ["双层齿轮装到中间的轴上。", "中号齿轮和双层齿轮啮合。", "我转动中号齿轮，检查它是否啮合好。"],
        [CG, G2],
    ),
    ("remark", "zh", ["嗯……那个……小的，应该是放右边。", "我家的猫刚跳上桌子。", "好了，就这些。"], [G3]),
    ("state", "zh", ["中间的轴现在装着双层齿轮。", "这样，盖板就放好了。"], [CG, CP]),
    ("state", "zh", ["大齿轮已经装在左边的轴上了。"], [G1]),
    ("before", "zh", ["把双层齿轮装到中间的轴上以后，再把中号齿轮和它啮合。"], [CG, G2]),
    ("before", "zh", ["我把中号齿轮和双层齿轮啮合，当然在这之前已经把双层齿轮装到中间的轴上了。"], [CG, G2]),
    ("correction", "zh", ["双层齿轮装到左边的轴上。", "不对，等一下，不是左边，是中间的轴。"], [CG]),
    ("counting", "zh", ["第三个齿轮插到右边的轴上。", "最后一个零件是盖板，放到底板上。"], [G3, CP]),
    ("counting", "zh", ["另外两根轴中间那根装双层齿轮。"], [CG]),
    ("remark", "zh", ["我现在做的是把大齿轮放到左边的轴上。"], [G1]),
    ("remark", "zh", ["大齿轮放到左边的轴上。", "盖板呢？最后放到底板上。"], [G1, CP]),
    ("state", "zh", ["右边的轴：小齿轮。", "左边的轴：大齿轮。"], [G3, G1]),
    (
        "state",
        "zh",
        ["双层齿轮在中间的轴上。", "中号齿轮放在双层齿轮上面，让它们咬合。", "最后是盖板，放在底板上。"],
        [CG, G2, CP],
    ),
    ("remark", "zh", ["先弄小的，再弄大的。"], [G3, G1]),
    ("remark", "zh", ["我把大齿轮插到左边的轴上，然后检查一下它能不能转。"], [G1]),
    ("correction", "zh", ["双层齿轮不是放在左边的轴上，而是放在中间的轴上。"], [CG]),
    ("counting", "zh", ["大齿轮装到左边的轴上。", "在它旁边，中间的轴上，装双层齿轮。"], [G1, CG]),
]

CASES += [
    # ------------------------------------------------------------------ retractions and negated steps
    ("correction", "en", ["Put the double gear on the left shaft.", "No, that's wrong.", "The middle shaft."], [CG]),
    (
        "correction",
        "de",
        ["Das Doppelzahnrad kommt auf die linke Welle.", "Nein, das ist falsch.", "Auf die mittlere."],
        [CG],
    ),
    ("correction", "zh", ["把双层齿轮装到左边的轴上。", "这是错的。", "应该装到中间的轴上。"], [CG]),
    ("remark", "en", ["Insert the large gear onto the left shaft and make sure it is fully seated."], [G1]),
    ("remark", "en", ["Slide the small gear onto the right shaft to check that it fits."], [G3]),
    ("remark", "zh", ["别把大齿轮放到中间的轴上。", "大齿轮放到左边的轴上。"], [G1]),
    ("remark", "zh", ["我把小齿轮插到右边的轴上看看合不合适。"], [G3]),
]

NO_STEP: list[tuple[str, list[str]]] = [
    ("en", ["Don't put the big gear on the middle shaft."]),
    ("en", ["Put the big gear on the middle shaft, that's wrong."]),
    ("en", ["A common mistake is to push the small gear onto the left shaft."]),
    ("en", ["Now I'm turning the medium gear to test the mesh with the double gear."]),
    ("de", ["Mein Kollege legt das große Zahnrad immer auf die Grundplatte, das ist aber falsch."]),
    ("de", ["Ich drehe das mittlere Zahnrad, um den Eingriff mit dem Doppelzahnrad zu testen."]),
    ("de", ["Heute bauen wir das kleine Getriebe zusammen."]),
    ("zh", ["很多人会把大齿轮放到中间的轴上，这是错的。"]),
    ("zh", ["先说一下，这套齿轮是我自己做的。"]),
    ("zh", ["我用手转一下中号齿轮，试试它和双层齿轮啮合得好不好。"]),
]
"""Talk that names parts but no step: alone, it is no plan at all."""
