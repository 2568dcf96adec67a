"""The HTML semantic-map page (``OUT_DIR/semantic_map.html``) and the headless Chromium that renders it."""
