# tests for verify/ (filled by its unit's work)
