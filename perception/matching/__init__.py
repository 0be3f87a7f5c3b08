"""Mask-to-name matching: matchers behind one interface, refinement rounds, and the matching study.

Modules: ``base`` (interface, Hungarian assignment, ``MatchError``), ``features`` (metric mask
features), ``descriptor``, ``learned``, ``vlm``, ``manual`` (matchers), ``refine`` (review rounds),
``summary`` (review markdown + PNG), ``layouts`` (randomized simulated views) and ``study``.
"""
