# tests for synth/ (filled by its unit's work)
