"""Images: tone mapping (linear to sRGB) and atomic file writing."""
