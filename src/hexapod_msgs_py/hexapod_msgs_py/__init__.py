"""Shared typed contract of the hexapod demining walker: names, QoS, leg order, action encoding and conversions to standard ROS messages."""
