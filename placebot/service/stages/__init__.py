"""The stages of a place request, as functions: rank, verify, plan, execute. Each takes what it
needs and returns plain results, raising ``RequestError`` with the protocol's code when the
request cannot go on; :mod:`placebot.service.pipeline` runs them in order."""
