# The state of one container of an introspection server, published on every transition and
# as a heartbeat.
Header header

# The container's path in the server, e.g. /SM_ROOT or /SM_ROOT/CHILD
string path

# The states the container starts in (drawn as arcs from the container's entry)
string[] initial_states

# The states running now
string[] active_states

# The container's userdata: its dictionary, pickled (protocol 2) and base64-encoded
string local_data

# Why this message was sent (HEARTBEAT, a transition, ...)
string info
