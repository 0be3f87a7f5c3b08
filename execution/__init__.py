"""Reactive execution of BT plans (the paper's Algorithm 1) with recovery, and the execution study.

Light at import: the simulator, perception and Prefect are imported only by the modules that need them.
"""
