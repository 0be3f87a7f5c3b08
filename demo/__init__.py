"""Narrated demonstration synthesis: scene motion, speech, rendering, muxing, contact sheets."""
