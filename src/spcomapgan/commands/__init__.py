"""The bodies of the command-line commands that are not pipeline stages: ``map-session``, ``evaluate``, ``complete``."""
