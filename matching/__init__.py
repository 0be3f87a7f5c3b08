"""Mask-to-name matching: detection, matchers behind one interface, refinement rounds, the matching study.

Modules: ``detect`` (numbered masks and the annotated image), ``renders`` (reference renders of each
part), ``errors`` (``MatchError``), ``base`` (interface, Hungarian assignment), ``features`` (metric
mask features), ``descriptor``, ``learned``, ``vlm``, ``manual`` (matchers), ``refine`` (review
rounds), ``summary`` (review markdown + PNG), ``layouts`` (randomized simulated views) and ``study``.
"""
