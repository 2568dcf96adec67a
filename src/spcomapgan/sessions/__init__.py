"""Recorded robot sessions: ROS maps, session readers, map-session / query, real-space evaluation."""
