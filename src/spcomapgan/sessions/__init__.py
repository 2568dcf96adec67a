"""Recorded robot sessions: session readers, the occupancy map, the semantic map, mapping a session,
``query``, the real-space evaluation and session validation."""
