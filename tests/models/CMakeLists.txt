# tests for models/ (filled by its unit's work)
