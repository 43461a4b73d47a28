# tests for runtime/ (filled by its unit's work)
