# The structure of one container of an introspection server.
Header header

# The container's path in the server, e.g. /SM_ROOT
string path

# The labels of its children
string[] children

# Its internal edges: edge i leaves outcomes_from[i] with outcome internal_outcomes[i] and goes
# to outcomes_to[i] (a child label or a container outcome; 'None': the outcome falls through)
string[] internal_outcomes
string[] outcomes_from
string[] outcomes_to

# The outcomes of the container itself
string[] container_outcomes
