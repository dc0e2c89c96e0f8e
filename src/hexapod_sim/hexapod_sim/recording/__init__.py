"""Recording the graph into an MCAP bag: the subscriber node (:mod:`.recorder_node`).

The file format side, writing and reading, is :mod:`hexapod_msgs_py.bag`.
"""
