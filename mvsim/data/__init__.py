"""What runs write and how it is read back: the recorder, run directories, readers, playback."""
