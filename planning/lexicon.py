"""Per-language lexicon of the offline planner: the language's structure, never a scene's things.

Words map to tags: modifiers (size, length, colour, position, index), the verbs every assembly shares
(put, pick up, check, turn), prepositions (target, source, genitive), pronouns, correction and
negation markers, sequencing and order words, deixis and filler. What a scene's things are called
(nouns and their modifiers) comes from the scene spec's ``words``, and each skill's verbs from the
domain spec (:mod:`planning.vocabulary` joins the three), so no part or fixture word lives here.

Entries are normalised with :func:`planning.text.fold` (lower case, umlauts folded, ß → ss).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from schemas import Language

TagKind = Literal[
    "head",  # a noun naming a kind of object (the scene's nouns; "one" = any kind)
    "feat",  # a modifier: size, length, colour, position, index, or one of the scene's modifiers
    "num",  # a number word; an index next to a head, a step number in feedback
    "ord",  # an ordinal word; an index before a head, else a sequencing word
    "verb",  # value: a skill name (the domain's verbs), "put" (any skill), "pick", "check", "turn" (spin a part)
    "prep",  # value: "target", "source", "of", "obj" (Chinese 把), "ofpost" (Chinese 上的)
    "pron",
    "corr",  # "no, sorry", "I mean", 不对
    "neg",  # "not"
    "seq",  # first, then, finally
    "side",  # "side" in "on the left side"
    "noise",  # nouns that are not scene objects: table, robot (and the scene's own "other" words)
    "step",  # "step" in feedback
    "edit",  # value: "delete", "swap", "add", "approve"
    "where",  # value: "last", "after", "before", "end", "start"
    "stop",
    "rel",  # value: "next", "far", "between": a place given by another thing ("next to the big gear")
    "order",  # "before"/"after" (+ clause or "that"), "before_that", "before_post" (Chinese 之前 after its clause)
    "conj",  # "and": where a second verb starts a second clause
    "count",  # Chinese 数 / 起 in 从左数第二根: counting from a side
    "wrong",  # value: "noun" (a mistake, 错误): the sentence talks about an error, not a step
]


@dataclass(frozen=True)
class Tag:
    """What one word or phrase means to the grounding."""

    kind: TagKind
    value: str = ""
    feats: frozenset[str] = field(default_factory=frozenset)
    number: int = 0


def _head(category: str, *feats: str) -> Tag:
    return Tag("head", category, frozenset(feats))


def _feat(*feats: str) -> Tag:
    return Tag("feat", "", frozenset(feats))


def _t(kind: TagKind, value: str = "") -> Tag:
    return Tag(kind, value)


def _n(kind: TagKind, number: int) -> Tag:
    return Tag(kind, "", frozenset({f"idx:{number}"}), number)


LAST = Tag("ord", "", frozenset({"rank:last"}), -1)
"""An ordinal "last" before a noun: the last in the row (``rank:last``), not "finally"."""
WRONG = Tag("corr", "wrong")
"""A judgement that what was just said is wrong: a correction when a replacement follows, else a retraction."""


def _numbers(words: str, ordinals: str) -> tuple[tuple[str, Tag], ...]:
    """Rows for the numbers 4 … 10 (step numbers in feedback): the word or digit, and the ordinal."""
    rows: list[tuple[str, Tag]] = []
    for n, (word, ordinal) in enumerate(zip(words.split(), ordinals.split(), strict=True), start=4):
        rows.append((f"{word}|{n}", _n("num", n)))
        rows.append((f"{ordinal}|第{n}" if ordinal.startswith("第") else ordinal, _n("ord", n)))
    return tuple(rows)


MID = ("size:m", "pos:m")

# Each table row: (space-separated phrases joined by "|", tag). English and German phrases are
# word sequences; Chinese phrases are character strings.
_EN: tuple[tuple[str, Tag], ...] = (
    ("one|ones|piece|part|thing|guy", _head("one")),
    ("large|big|biggest|largest|huge|giant|bigger|larger|great|jumbo|major", _feat("size:l")),
    ("small|little|tiny|smallest|smaller|mini|miniature|wee|littlest|teeny|minor", _feat("size:s")),
    ("medium|medium sized|mid sized|mid size|midsize|midsized|middle sized|intermediate|moderate", _feat("size:m")),
    ("middle|center|centre|central|centered|midway|inner|median", _feat(*MID)),
    ("long|longer|longest|tall|taller|tallest|high|higher|highest", _feat("len:l")),
    ("short|shorter|shortest|thin|thinner|thinnest|stubby|squat|stumpy", _feat("len:s")),
    ("red|reddish", _feat("col:red")),
    ("orange", _feat("col:orange")),
    ("yellow|gold|golden|brass|brassy|yellowish", _feat("col:yellow")),
    ("green|greenish", _feat("col:green")),
    ("blue|bluish|navy", _feat("col:blue")),
    ("purple|violet", _feat("col:purple")),
    ("black", _feat("col:black")),
    ("white", _feat("col:white")),
    ("grey|gray|silver|silvery|greyish|grayish|metallic", _feat("col:grey")),
    ("left|leftmost|left hand|lefthand", _feat("pos:l")),
    ("right|rightmost|right hand|righthand", _feat("pos:r")),
    ("one|1|number one|no 1", _n("num", 1)),
    ("two|2|number two|no 2|to|too", _n("num", 2)),
    ("three|3|number three|no 3|tree", _n("num", 3)),
    ("number|nr|num", _t("stop", "cls")),
    ("the|a|an", _t("stop", "art")),
    ("first|1 st", _n("ord", 1)),
    ("second|2 nd", _n("ord", 2)),
    ("third|3 rd", _n("ord", 3)),
    *_numbers("four five six seven eight nine ten", "fourth fifth sixth seventh eighth ninth tenth"),
    (
        "put|go|goes|went|gone|sit|sits|sat|belong|belongs|move|bring|attach|add|slot|land|end up|fits",
        _t("verb", "put"),
    ),
    (
        "pick|grab|take|took|taken|lift|grasp|hold|get|got|fetch|collect|seize|pick up|picked up|reach",
        _t("verb", "pick"),
    ),
    ("check|look|inspect|verify|see|test|make sure|examine|confirm", _t("verb", "check")),
    ("spin|spins|turn|rotate|wiggle|align|twist", _t("verb", "turn")),
    (
        "start with|begin with|starting with|beginning with|start off with|starts with|begins with|"
        "started with|began with|kick off with|first with",
        _t("seq"),
    ),
    ("with|together with|along with", _t("prep", "with")),
    (
        "onto|on|to|into|in|over|against|upon|on top of|on to|down onto|atop|around|at|toward|towards|"
        "right on|right onto|right into|right over|right on top of|right above|right at|right in",
        _t("prep", "target"),
    ),
    ("from|off|out of|away from", _t("prep", "source")),
    ("of", _t("prep", "of")),
    ("it|its|that|this|them|these|those|that one|this one|same one|same", _t("pron")),
    (
        "no|nope|sorry|i mean|actually|wait|rather|correction|scratch that|oops|my bad|i meant|or rather|"
        "make that|instead|that is|i e|in other words|namely",
        _t("corr"),
    ),
    ("not|never|isnt|doesnt|don t|doesn t|didn t|do not|does not|did not", _t("neg")),
    ("wrong|incorrect|that s wrong|that is wrong|that s not right|that is not right|isn t right", WRONG),
    ("mistake|mistakes|error|errors", _t("wrong", "noun")),
    ("next to|beside|alongside|adjacent to|right next to|neighbouring|neighboring|closest to", _t("rel", "next")),
    ("farthest from|furthest from|farthest away from|furthest away from", _t("rel", "far")),
    ("between|in between", _t("rel", "between")),
    ("before", _t("order", "before")),
    ("after", _t("order", "after")),
    (
        "earlier|previously|beforehand|but first|first though|prior to that|before then|before this",
        _t("order", "before_that"),
    ),
    ("in place|into place|in position|into position", _t("verb", "put")),
    ("and", _t("conj")),
    ("last|final", LAST),
    (
        "then|next|now|finally|lastly|last|after that|afterwards|after|start|started|begin|first of all|"
        "to finish|to start|and then|second|third|subsequently|eventually|at the end|in the end|first thing|"
        "first things first|first off|first up|to begin|to begin with",
        _t("seq"),
    ),
    ("side|end|position|spot|slot", _t("side")),
    ("table|desk|bench|tray|rack|hand|alignment|robot|gripper", _t("noise")),
    ("step|steps|stage|subtask|task", _t("step")),
    ("drop|remove|delete|skip|omit|cut|get rid of|leave out|eliminate|erase|scrap", _t("edit", "delete")),
    (
        "swap|switch|exchange|interchange|reverse|flip|trade|wrong way round|wrong way around|the wrong order|"
        "in the wrong order|reversed|mixed up|out of order|the other way round|the other way around",
        _t("edit", "swap"),
    ),
    ("add|missing|forgot|forgotten|missed|append|include|lacks|lacking", _t("edit", "add")),
    ("approve|approved|correct|fine|perfect|good|great|looks good|all good|lgtm|ok|okay", _t("edit", "approve")),
    ("last|final|ultimate|to the end|at the end|the very end|very last", _t("where", "last")),
    ("before|ahead of|prior to", _t("where", "before")),
    ("after|following|behind", _t("where", "after")),
    ("beginning|front|start|to the front|to the start|at the start", _t("where", "start")),
    (
        "all right|whole|entire|everything|am|the|a|an|so|i|im|m|ill|ll|ive|ve|id|we|you|me|my|your|our|"
        "is|are|was|were|be|been|being|s|re|d|"
        "okay|ok|alright|right now|yeah|yes|well|um|uh|uhm|hmm|er|like|just|here|there|down|up|now|also|"
        "let|lets|us|very|really|should|would|could|can|will|do|does|did|done|have|has|had|gently|carefully|"
        "properly|all|way|so that|until|which|who|what|where|when|while|again|over here|over there|other|"
        "another|by|for|about|some|any|each|every|please|thanks|kind of|sort of|basically|simply|"
        "as|if|but|or|than|how|then|start|started|starting|by inserting|lets see|good|nice|great|great job|"
        "little bit|bit|firmly|straight|fully|all the way|freely|down on|top|as well|together|both|one by one|"
        "his|her|their|remaining|free|empty|spare|vacant|unused|left over|leftover|that s left|is left|"
        "as you can see|you can see|you see|as you see|done with|finished with|through with|"
        "a tight fit|a snug fit|a good fit|a perfect fit|a nice fit|tight fit|snug fit",
        _t("stop"),
    ),
)

_DE: tuple[tuple[str, Tag], ...] = (
    ("teil|stuck|ding|bauteil", _head("one")),
    ("gross|grosst|riesig|dick|breit|grosser|grossere|maxi|grossen|riesen", _feat("size:l")),
    ("klein|kleinst|winzig|mini|kleiner|kleinere|schmal|kleinen", _feat("size:s")),
    ("mittelgross|mittelgrosst|mittel|halbgross|normal|normalgross", _feat("size:m")),
    ("mittler|mittl|mitte|zentral|zentrum|mittig|innen", _feat(*MID)),
    ("lang|langer|langst|hoh|hoher|hochst", _feat("len:l")),
    ("kurze|kurzen|kurzere|kurzeren|kurzeste|kurzesten|niedrig|niedriger|dunn|dunner", _feat("len:s")),
    ("rot|rotlich", _feat("col:red")),
    ("orange|orangefarben", _feat("col:orange")),
    ("gelb|gold|golden|goldfarben|messing|messingfarben", _feat("col:yellow")),
    ("grun|grunlich", _feat("col:green")),
    ("blau|blaulich", _feat("col:blue")),
    ("lila|violett", _feat("col:purple")),
    ("schwarz", _feat("col:black")),
    ("weiss", _feat("col:white")),
    ("grau|silber|silbern|silberfarben|metallisch", _feat("col:grey")),
    ("link|linker hand|links|ganz links", _feat("pos:l")),
    ("recht|rechter hand|rechts|ganz rechts", _feat("pos:r")),
    ("eins|1|nummer eins|nr 1", _n("num", 1)),
    ("zwei|2|zwo|nummer zwei|nr 2|beiden|beide", _n("num", 2)),
    ("drei|3|nummer drei|nr 3", _n("num", 3)),
    ("nummer|nr", _t("stop", "cls")),
    ("der|die|das|den|dem|des|ein|eine|einen|einem|einer|eines", _t("stop", "art")),
    ("erst|ersten|1 te", _n("ord", 1)),
    ("zweit|2 te", _n("ord", 2)),
    ("dritt|3 te", _n("ord", 3)),
    *_numbers("vier funf sechs sieben acht neun zehn", "viert funft sechst siebt acht neunt zehnt"),
    (
        "setz|gesetzt|aufsetz|aufgesetzt|stell|gestellt|bring|gebracht|kommt|komm|kam|geh|geht|ging|sitz|"
        "sitzt|saß|sass|gehort|anbring|angebracht|befestig|tu|tue|getan|pack|gepackt|lass|lassen|mach|"
        "bekomm|bekommt|kriegt|krieg|erhalt",
        _t("verb", "put"),
    ),
    (
        "nimm|nehm|nehme|nahm|genommen|greif|gegriffen|hol|geholt|heb|gehoben|aufheb|aufgehoben|schnapp|"
        "fass|gefasst|halt|gehalten|pick|aufnehm|aufgenommen",
        _t("verb", "pick"),
    ),
    (
        "pruf|gepruft|kontrollier|kontrolliert|schau|geschaut|seh|sieht|gesehen|check|gecheckt|test|"
        "getestet|uberprufen|uberpruf|kuck|guck|probier|vergewisser",
        _t("verb", "check"),
    ),
    ("dreh|gedreht|wackel|ruttel", _t("verb", "turn")),
    ("beginne mit|fange mit|anfangen mit|starte mit|beginnen mit|angefangen mit|begonnen mit", _t("seq")),
    ("mit", _t("prep", "with")),
    (
        "auf|an|in|uber|zu|zum|zur|oben auf|drauf auf|um|bis|oben|obendrauf|hinein|ins|aufs|ans",
        _t("prep", "target"),
    ),
    ("von|vom|aus|weg", _t("prep", "source")),
    ("es|ihn|sie|ihm|das teil|dieses|dieser|diese|jenes|das da|dies|selbe|selben|dasselbe", _t("pron")),
    ("darauf|darin|darein|daran|drin", _t("pron", "target")),  # "onto it", "into it"
    ("falsch|ist falsch|das ist falsch|nicht richtig|stimmt nicht|das stimmt nicht", WRONG),
    ("fehler|fehlern", _t("wrong", "noun")),
    ("neben|direkt neben|gleich neben", _t("rel", "next")),
    ("am weitesten von|am weitesten weg von|am weitesten entfernt von", _t("rel", "far")),
    ("zwischen", _t("rel", "between")),
    ("bevor|ehe", _t("order", "before")),
    ("nachdem", _t("order", "after")),
    ("vorher|davor|zuvor|noch davor|vordem", _t("order", "before_that")),
    ("und", _t("conj")),
    ("an ihrem platz|an seinem platz|an ihren platz|an seinen platz|an ort und stelle|in position", _t("verb", "put")),
    ("letzt", LAST),
    (
        "nein|sorry|entschuldigung|ich meine|quatsch|moment|halt stopp|stopp|vielmehr|pardon|"
        "verzeihung|ich mein|korrektur|besser gesagt|oh nein|ne|nee|das heisst|sprich|beziehungsweise|bzw",
        _t("corr"),
    ),
    ("nicht|kein|keine|nich", _t("neg")),
    (
        "zuerst|dann|danach|jetzt|nun|schliesslich|zum schluss|zuletzt|anschliessend|als erstes|als nachstes|"
        "erstens|zweitens|drittens|letztens|hinterher|daraufhin|am ende|zum abschluss|abschliessend|"
        "nachstes|nachster|spater|weiter|und dann|sodann|im anschluss|erstmal|zunachst",
        _t("seq"),
    ),
    ("seite|ende|stelle|position|platz", _t("side")),
    ("tisch|werkbank|ablage|ausrichtung|roboter|greifer|hand", _t("noise")),
    ("schritt|schritte|schritts|schritten|stufe|arbeitsschritt", _t("step")),
    (
        "streich|gestrichen|entfern|losch|weglass|weg lassen|weglassen|raus|raus damit|uberspring|tilg",
        _t("edit", "delete"),
    ),
    (
        "tausch|vertausch|vertauscht|getauscht|umdreh|wechsel|austausch|umkehr|verkehrt herum|falsch herum|"
        "falsche reihenfolge|falschen reihenfolge|reihenfolge|verkehrt|umgekehrt|andersherum",
        _t("edit", "swap"),
    ),
    ("fehlt|fehlen|hinzufug|erganz|vergess|vergessen|noch|zusatzlich|einfug", _t("edit", "add")),
    (
        "passt|gut|richtig|korrekt|ok|okay|einverstanden|genehmigt|stimmt|perfekt|prima|alles gut|in ordnung",
        _t("edit", "approve"),
    ),
    (
        "letzt|letzten|ans ende|an das ende|nach hinten|ganz nach hinten|zuletzt|zum schluss|ganz hinten",
        _t("where", "last"),
    ),
    ("vor", _t("where", "before")),
    ("nach|hinter", _t("where", "after")),
    ("anfang|beginn|vorne|nach vorne|ganz nach vorne|zuerst", _t("where", "start")),
    (
        "der|die|das|den|dem|des|ein|also|so|ich|wir|du|man|mir|mich|uns|dir|noch mal|nochmal|mal|ja|"
        "genau|na|okay|ok|gut|jetzt|hier|da|dort|hab|habe|hat|haben|ist|sind|war|wird|werden|wurde|sein|"
        "kurz|schon|eben|einfach|dann mal|sich|ob|alles|dass|sodass|so dass|damit|wie|was|wo|wenn|weil|"
        "zusammen|richtig|vorsichtig|fest|ganz|bitte|ah|ahm|ah ja|hm|hmm|mhm|aha|also gut|los|gehts|sieht|"
        "aus|sieht gut aus|lasst|werde|kann|muss|soll|sollte|will|noch|nun mal|sauber|gerade|fertig|"
        "herunter|runter|hinunter|nach unten|oben|dran|dabei|her|hin|durch|mein|dein|ihr|unser|euer|immer|"
        "ubrig|restlich|ander|beid|frei|leer|wie man sieht|man sieht|sieht man|fertig mit",
        _t("stop"),
    ),
)

_ZH: tuple[tuple[str, Tag], ...] = (
    ("那个|这个|那只|这只|那块|这块|那根|这根|零件|部件|东西|件", _head("one")),
    ("大|最大|大号|大型|较大|更大|粗|巨大|大大", _feat("size:l")),
    ("小|最小|小号|小型|较小|更小|小小|细|迷你", _feat("size:s")),
    ("中等|中号|中型|中等大小|中等尺寸|不大不小|中不溜|适中|中尺寸|中大小", _feat("size:m")),
    ("中|中间|中央|正中|当中|正中间|中心|中部|居中", _feat(*MID)),
    ("长|较长|更长|最长|长的|高|较高|更高|最高|高的", _feat("len:l")),
    ("短|较短|更短|最短|短的|矮|较矮|更矮|最矮|矮的|薄|扁", _feat("len:s")),
    ("红色|红的", _feat("col:red")),
    ("橙色|橘色", _feat("col:orange")),
    ("黄色|金色|金黄色|黄铜色|黄的|金的", _feat("col:yellow")),
    ("绿色|绿的", _feat("col:green")),
    ("蓝色|蓝的|蓝|深蓝色", _feat("col:blue")),
    ("紫色|紫的", _feat("col:purple")),
    ("黑色|黑的", _feat("col:black")),
    ("白色|白的", _feat("col:white")),
    ("灰色|灰的|银色|银的|银白色|金属色", _feat("col:grey")),
    ("左|左边|左侧|最左|最左边|最左侧|左手|左面|左手边", _feat("pos:l")),
    ("右|右边|右侧|最右|最右边|最右侧|右手|右面|右手边", _feat("pos:r")),
    ("一|1", _n("num", 1)),
    ("二|两|2", _n("num", 2)),
    ("三|3", _n("num", 3)),
    ("第一|第1|一号|1号", _n("ord", 1)),
    ("第二|第2|二号|2号|两号", _n("ord", 2)),
    ("第三|第3|三号|3号", _n("ord", 3)),
    *_numbers("四 五 六 七 八 九 十", "第四 第五 第六 第七 第八 第九 第十"),
    ("根|个|块|只|条|支|片|号|一根|一个|一块|一只|一条|一片|这套|那套|一套|整套", _t("stop", "cls")),
    ("弄|移|移到|挪|搬|对准|就位|归位|到位", _t("verb", "put")),
    ("拿|拿起|拿来|拿起来|取|取出|抓|抓起|捡|捡起|拾|拾起|提起|夹|夹起|握|举起", _t("verb", "pick")),
    ("检查|看|看看|看一下|确认|瞧|观察|测试|试试|试一下|核对|看起来|检验", _t("verb", "check")),
    ("转|转一下|转动|转一转|拧|晃|晃一晃", _t("verb", "turn")),
    ("到|在|上|对|往|朝|至|于|到了|在了|进|进去", _t("prep", "target")),
    ("和|跟|与|同", _t("prep", "with")),
    ("从", _t("prep", "source")),
    ("把|将|拿着", _t("prep", "obj")),
    ("上的|里的|旁的|边上的|上面的", _t("prep", "ofpost")),
    ("它|它们|他|她|他们|这|那|此|这个东西|那个东西|这一个|那一个", _t("pron")),
    (
        "不好意思|说错|我是说|应该是|哦不|抱歉|对不起|更正|纠正|搞错|弄错|不不|我的意思是|准确地说|"
        "哎呀|等等|等一下|也就是|也就是说|就是说",
        _t("corr"),
    ),
    ("不是|不|没|别|并非|而不是", _t("neg")),
    ("不对|错了|说错了|搞错了|弄错了|错的|是错的|错误的|不正确|不对的", WRONG),
    ("错误|失误", _t("wrong", "noun")),
    ("旁边|隔壁|挨着|紧挨着|相邻|相邻的", _t("rel", "next")),
    ("最远|最远的", _t("rel", "far")),
    (
        "在那之前|在此之前|在这之前|那之前|这之前|此前|再之前|在那以前|在这以前|那以前|事先|先前",
        _t("order", "before_that"),
    ),
    ("之前|以前", _t("order", "before_post")),
    ("数|起|数起|开始数|算起", _t("count")),
    ("最后", LAST),
    ("首先|先|然后|接着|再|最后|之后|接下来|随后|后来|最终|开始|一开始|紧接着|完了|完后|以后|末了", _t("seq")),
    ("边|侧|面|端|头|位置", _t("side")),
    ("桌子|桌|桌面|对齐|情况|机器人|夹爪|手", _t("noise")),
    ("步|步骤|一步|第步", _t("step")),
    ("删除|删掉|删|去掉|去除|不要|拿掉|移除|省略|跳过|删去|取消|多了|多余", _t("edit", "delete")),
    ("交换|调换|对调|互换|颠倒|换一下|调过来|反了|顺序反|弄反|颠倒了|顺序错了|换个顺序", _t("edit", "swap")),
    ("加|加上|添加|补上|补充|漏了|少了|缺|缺了|增加|遗漏|忘了", _t("edit", "add")),
    ("可以|没问题|对|正确|很好|不错|好的|行|同意|通过|批准", _t("edit", "approve")),
    ("最后|末尾|最后面", _t("where", "last")),
    ("前|前面|之前|以前", _t("where", "before")),
    ("后|后面|之后|以后", _t("where", "after")),
    ("开头|最前面|最前|开始|先做|最先", _t("where", "start")),
    (
        "的|了|着|过|我|我们|你|您|咱们|好|嗯|啊|呃|哦|吧|呢|吗|就|是|也|都|还|一下|一个|一根|"
        "然后呢|这样|那样|这么|那么|这里|那里|这儿|那儿|里|面上|上面|上去|下去|进去|下|下来|起来|来|去|"
        "刚才|刚刚|现在|已经|要|想|会|可以|得|地|让|使|使得|给|一起|好了|就是|其实|大概|一点|一些|"
        "用|用来|很|比较|稍微|轻轻|慢慢|注意|小心|确保|一直|直到|完成|结束|没有问题|问题|没有|有|"
        "所以|因为|如果|这次|那次|大小|尺寸|它的|外面|里面|好像|似乎|应该|能|是否|没错|剩下|剩下的|剩余|其余|"
        "另外|另|另一|空着|空的|空着的|很多人|有人|别人|大家|全部|谢谢|观看|可以看到|你看|大家看",
        _t("stop"),
    ),
)

LEXICON: dict[Language, tuple[tuple[str, Tag], ...]] = {"en": _EN, "de": _DE, "zh": _ZH}
"""The raw tables, one per narration language."""
