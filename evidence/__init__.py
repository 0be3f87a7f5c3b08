"""Visual evidence of a demonstration for planning: which part moved where, and when."""
