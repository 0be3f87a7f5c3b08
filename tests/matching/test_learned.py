"""The learned matcher: trained from scratch on the project's own renders (a small run here),
cached by a content hash of scene + config + code, one-to-one with reviewer constraints."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest

from matching.detect import Detection, detect
from matching.errors import MatchError
from matching.layouts import TrialWorld, truth
from matching.learned import LearnedMatcher, TrainConfig, TrainedModel, cache_key, cache_path, load_or_train
from schemas.scene import GearGeometry, Scene
from specs import load_scene

SMALL = TrainConfig(views=12, clutter_views=4, variants=1, epochs=25, batch=32)


@pytest.fixture(scope="module", autouse=True)
def own_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """A data dir of this module's own, so the cache starts empty however often the module runs in one session
    or one tests folder (mutmut runs it again in the folder its stats run trained in)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VIDEO2BT_HOME", str(tmp_path_factory.mktemp("learned-home")))
        yield


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def model(scene: Scene) -> TrainedModel:
    assert not cache_path(scene, SMALL).exists()
    return load_or_train(scene, SMALL)


@pytest.fixture(scope="module")
def views(scene: Scene) -> list[tuple[Detection, dict[int, str | None]]]:
    tw = TrialWorld(scene)
    out = []
    try:
        for seed in (0, 2):
            cap = tw.capture(seed)
            det = detect(cap.rgb, cap.depth, cap.camera, scene)
            out.append((det, truth(tuple((m.number, m.pixels) for m in det.masks), cap)))
    finally:
        tw.close()
    return out


def test_training_is_cached_by_content_hash(scene: Scene, model: TrainedModel) -> None:
    path = cache_path(scene, SMALL)
    assert path.exists() and path.parent.name == "matcher"
    assert model.meta["samples"] > 100 and model.meta["train_accuracy"] > 0.8
    assert model.meta["none_samples"] > 0  # distractor masks of the cluttered views teach the class "none"
    t0 = time.perf_counter()
    again = load_or_train(scene, SMALL)
    assert time.perf_counter() - t0 < 2.0 and again.meta == model.meta  # loaded, not retrained
    gear1 = scene.object("gear1")
    assert isinstance(gear1.geometry, GearGeometry)
    bigger = gear1.model_copy(update={"geometry": gear1.geometry.model_copy(update={"radius": 0.05})})
    changed = scene.model_copy(update={"objects": tuple(bigger if o.id == "gear1" else o for o in scene.objects)})
    assert cache_key(changed, SMALL) != cache_key(scene, SMALL)
    other = TrainConfig(views=13, clutter_views=4, variants=1, epochs=25, batch=32)
    assert cache_key(scene, other) != cache_key(scene, SMALL)


def test_learned_matcher_matches_views(
    scene: Scene, model: TrainedModel, views: list[tuple[Detection, dict[int, str | None]]]
) -> None:
    lm = LearnedMatcher(scene, SMALL, model=model)
    correct = 0
    for det, gt in views:
        r = lm.match(det, scene, {})
        assert sorted(r.as_dict().values()) == sorted(scene.ids("part"))
        assert all(p.score is not None and 0.0 <= p.score <= 1.0 for p in r.pairs)
        correct += sum(1 for m, n in r.as_dict().items() if gt[m] == n)
        p = lm.scores(det, scene)
        assert p.shape == (5, 5)
        none = lm.none_scores(det)
        assert none.shape == (5,) and ((p.sum(axis=1) + none) > 0.999).all()  # parts and none: one softmax
    assert correct >= 8  # of 10, even after this tiny training run


def test_constraints_and_wrong_scene(
    scene: Scene, model: TrainedModel, views: list[tuple[Detection, dict[int, str | None]]]
) -> None:
    lm = LearnedMatcher(scene, SMALL, model=model)
    det, gt = views[0]
    forced = next(n for n in scene.ids("part") if n != gt[2])
    assert lm.match(det, scene, {2: forced}).as_dict()[2] == forced
    fewer = scene.model_copy(update={"objects": tuple(o for o in scene.objects if o.id != "gear3")})
    with pytest.raises(MatchError, match="trained for parts"):
        LearnedMatcher(fewer, SMALL, model=model)
