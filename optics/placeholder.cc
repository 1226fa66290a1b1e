// Replaced by the optics sources.
