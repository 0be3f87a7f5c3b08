"""The offline learned matcher: a small CNN on metric top-down crops of each mask (RGB + depth).

Training data are views the project renders itself (:mod:`.layouts`: random layouts, yaw, lights,
camera jitter and noise, arm occlusion; and cluttered views, :mod:`.clutter`), cut into masks by the same
detector that runs at match time and labelled by the simulator's segmentation. Besides the parts the
network has one more class, *none*: a mask of no part (a distractor on the bench), so a cluttered view's
extra masks stay unnamed instead of taking a part's name. Each mask becomes a 48×48 top-down crop at 3 mm
a cell (height, occupancy, intensity) plus its metric shape vector, so the network sees true size.
Weights are cached under ``cache_dir("matcher")`` by a hash of the scene spec, the training config
and :data:`CODE_VERSION`; a changed scene trains a new model.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from matching.base import assign, part_names
from matching.detect import Detection, Mask, detect
from matching.errors import MatchError
from matching.features import shape, topdown_crop
from matching.layouts import TrialConfig, TrialWorld, mask_truth
from schemas.match import MatchResult
from schemas.scene import Scene

CODE_VERSION = "learned-v5"
"""Bump when the network, the crops or the training data change meaning (invalidates caches)."""

TRAIN_SEED_BASE = 1_000_000
"""Training views use seeds from here on; the study uses small seeds, so they never overlap."""


@dataclass(frozen=True)
class TrainConfig:
    """Size of the training run."""

    views: int = 120
    clutter_views: int = 60
    """Cluttered views on top: they teach the *none* class from their distractors."""
    variants: int = 2
    """Augmented copies per mask (random rotation, a random cut through the mask)."""
    epochs: int = 12
    batch: int = 64
    lr: float = 3e-3
    seed: int = 0
    threads: int = 1
    """Torch threads (at most the 2 cores): measured, one thread trains ~7× faster than two while other
    processes share the cores (OpenMP threads spin waiting for each other)."""
    trial: TrialConfig = field(default_factory=TrialConfig)


@dataclass(frozen=True)
class TrainedModel:
    """Loaded weights with what they were trained for."""

    names: tuple[str, ...]
    state: dict[str, Any]
    meta: dict[str, Any]


def cache_key(scene: Scene, cfg: TrainConfig) -> str:
    """Content hash of the scene spec + training config + code version."""
    blob = json.dumps(
        {"scene": scene.model_dump(mode="json"), "train": asdict(cfg), "code": CODE_VERSION}, sort_keys=True
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def cache_path(scene: Scene, cfg: TrainConfig) -> Path:
    """Where the weights for this scene and config live."""
    from storage.paths import cache_dir

    return cache_dir("matcher") / f"{cache_key(scene, cfg)}.pt"


def _network(n_classes: int) -> Any:
    import torch
    from torch import nn

    class Net(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.conv = nn.Sequential(
                nn.Conv2d(3, 16, 5, stride=2, padding=2),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Conv2d(16, 32, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Conv2d(32, 32, 3, padding=1),
                nn.ReLU(),
                nn.AdaptiveAvgPool2d(1),
                nn.Flatten(),
            )
            self.size = nn.Sequential(nn.Linear(5, 32), nn.ReLU())
            self.head = nn.Sequential(nn.Linear(64, 64), nn.ReLU(), nn.Dropout(0.2), nn.Linear(64, n_classes))

        def forward(self, crop: torch.Tensor, size: torch.Tensor) -> torch.Tensor:
            return self.head(torch.cat([self.conv(crop), self.size(size)], dim=1))

    return Net()


def _cut(mask: Mask, rng: np.random.Generator) -> Mask:
    """The mask with the points beyond a random line removed (keeps 55–95 %): occlusion augmentation."""
    xy = mask.points[:, :2]
    ang = rng.uniform(0, 2 * math.pi)
    proj = xy @ np.array([math.cos(ang), math.sin(ang)])
    keep = proj <= np.quantile(proj, rng.uniform(0.55, 0.95))
    return Mask(number=mask.number, pixels=mask.pixels, points=mask.points[keep], gray=mask.gray[keep])


def _sample(mask: Mask, rotate: float) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    return topdown_crop(mask, rotate), shape(mask).vector()


def training_set(scene: Scene, cfg: TrainConfig) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.int64]]:
    """Rendered, detected and labelled crops (with augmented variants) for ``cfg.views`` random views."""
    from matching.clutter import ClutterConfig

    names = part_names(scene)
    rng = np.random.default_rng(cfg.seed)
    crops, sizes, labels = [], [], []
    base = TRAIN_SEED_BASE + cfg.seed * 100_000
    for clutter, count, first in ((None, cfg.views, base), (ClutterConfig(), cfg.clutter_views, base + 50_000)):
        if count == 0:
            continue
        tw = TrialWorld(scene, cfg.trial, clutter=clutter)
        try:
            for k in range(count):
                cap = tw.capture(first + k)
                det = detect(cap.rgb, cap.depth, cap.camera, scene)
                for m in det.masks:
                    name = mask_truth(cap.labels, cap.names, m.pixels)
                    label = names.index(name) if name is not None else len(names)  # the last class: none
                    for v in range(cfg.variants + 1):
                        src = m if v == 0 or rng.random() < 0.5 else _cut(m, rng)
                        c, s = _sample(src, float(rng.choice([0.0, math.pi])) + rng.normal(0, 0.05))
                        if rng.random() < 0.5:
                            c = c[:, :, ::-1].copy()
                        crops.append(c)
                        sizes.append(s)
                        labels.append(label)
        finally:
            tw.close()
    return np.stack(crops), np.stack(sizes), np.asarray(labels, np.int64)


def train(scene: Scene, cfg: TrainConfig | None = None) -> TrainedModel:
    """Render the training views and fit the network from scratch."""
    import torch

    cfg = cfg or TrainConfig()
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    t0 = time.perf_counter()
    crops, sizes, labels = training_set(scene, cfg)
    t_data = time.perf_counter() - t0
    names = part_names(scene)
    net = _network(len(names) + 1)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=cfg.epochs)
    xc, xs, y = torch.from_numpy(crops), torch.from_numpy(sizes), torch.from_numpy(labels)
    gen = torch.Generator().manual_seed(cfg.seed)
    loss_f = torch.nn.CrossEntropyLoss()
    net.train()
    last = 0.0
    for _ in range(cfg.epochs):
        perm = torch.randperm(len(y), generator=gen)
        total = 0.0
        for i in range(0, len(y), cfg.batch):
            idx = perm[i : i + cfg.batch]
            opt.zero_grad()
            loss = loss_f(net(xc[idx], xs[idx]), y[idx])
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
        sched.step()
        last = total / len(y)
    net.eval()
    with torch.no_grad():
        acc = float((net(xc, xs).argmax(1) == y).float().mean())
    meta = {
        "samples": len(y),
        "none_samples": int((y == len(names)).sum()),
        "views": cfg.views,
        "data_s": round(t_data, 2),
        "train_s": round(time.perf_counter() - t0 - t_data, 2),
        "final_loss": round(last, 4),
        "train_accuracy": round(acc, 4),
        "code": CODE_VERSION,
    }
    return TrainedModel(names=names, state=net.state_dict(), meta=meta)


def load_or_train(scene: Scene, cfg: TrainConfig | None = None) -> TrainedModel:
    """The cached model for this scene + config, trained (and cached) when missing."""
    import torch

    cfg = cfg or TrainConfig()
    path = cache_path(scene, cfg)
    if path.exists():
        blob = torch.load(path, weights_only=False)
        return TrainedModel(names=tuple(blob["names"]), state=blob["state"], meta=dict(blob["meta"]))
    model = train(scene, cfg)
    tmp = path.with_suffix(".tmp")
    torch.save({"names": list(model.names), "state": model.state, "meta": model.meta}, tmp)
    tmp.replace(path)
    return model


class LearnedMatcher:
    """CNN probabilities per (mask, part), assigned one-to-one by the Hungarian algorithm."""

    name = "learned"

    def __init__(self, scene: Scene, cfg: TrainConfig | None = None, model: TrainedModel | None = None) -> None:
        import torch

        self.cfg = cfg or TrainConfig()
        self.model = model or load_or_train(scene, self.cfg)
        if self.model.names != part_names(scene):
            raise MatchError(
                f"model was trained for parts {list(self.model.names)}, scene has {list(part_names(scene))}"
            )
        torch.set_num_threads(self.cfg.threads)
        self._net = _network(len(self.model.names) + 1)
        self._net.load_state_dict(self.model.state)
        self._net.eval()

    def scores(self, detection: Detection, scene: Scene) -> NDArray[np.float64]:
        """Probability (masks × parts), averaged over the two major-axis orientations."""
        return self._probabilities(detection)[:, :-1]

    def none_scores(self, detection: Detection) -> NDArray[np.float64]:
        """Probability per mask that it shows no part (a distractor)."""
        return self._probabilities(detection)[:, -1]

    def _probabilities(self, detection: Detection) -> NDArray[np.float64]:
        """(masks × (parts + none)) softmax probabilities."""
        import torch

        if not detection.masks:
            return np.zeros((0, len(self.model.names) + 1))
        crops, sizes = [], []
        for m in detection.masks:
            for rot in (0.0, math.pi):
                c, s = _sample(m, rot)
                crops.append(c)
                sizes.append(s)
        with torch.no_grad():
            logits = self._net(torch.from_numpy(np.stack(crops)), torch.from_numpy(np.stack(sizes)))
            p = torch.softmax(logits, dim=1).numpy().reshape(len(detection.masks), 2, -1).mean(axis=1)
        return np.asarray(p, np.float64)

    def match(self, detection: Detection, scene: Scene, constraints: Mapping[int, str]) -> MatchResult:
        """Hungarian assignment on :meth:`scores` with the reviewer's pairs fixed."""
        if not detection.masks:
            raise MatchError("no masks to match: the detector found no parts")
        p = self._probabilities(detection)
        names = part_names(scene)
        return assign(p[:, :-1], detection.numbers, names, constraints, matcher=self.name, none=p[:, -1])
