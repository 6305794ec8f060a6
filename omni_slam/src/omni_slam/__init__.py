"""Rao-Blackwellised particle-filter SLAM (a GMapping port), map_saver, map_server and
offline replay.
"""
