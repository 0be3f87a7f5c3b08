"""The video front-end: media decoding and writing, transcription, key frames, speech regions."""
