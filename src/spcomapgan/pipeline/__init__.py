"""One module per DVC stage body (stages/<name>.py calls them)."""
