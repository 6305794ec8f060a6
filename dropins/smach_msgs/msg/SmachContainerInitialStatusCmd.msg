# A request to an introspection server: start the container at path in these states, with this
# userdata.
string path

# The state(s) the container should start in
string[] initial_states

# Userdata to merge into the container's: a dictionary, pickled (protocol 2) and base64-encoded
string local_data
