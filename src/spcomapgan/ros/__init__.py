"""ROS I/O: map_server files, bags (``import-bag``), the Nav2 navigation layer (``export``)."""
