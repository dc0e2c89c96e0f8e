"""Command-line tools of hexapod_terrain (console scripts; no ROS needed)."""
