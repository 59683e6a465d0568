"""One error type for malformed dataset input, carrying the file and line it was found at."""


class InputError(Exception):
    """Malformed or missing dataset input. The converters print it and exit with code 2."""

    def __init__(self, path, message, line=None):
        self.path = str(path)
        self.line = line
        where = self.path if line is None else "%s:%d" % (self.path, line)
        super().__init__("%s: %s" % (where, message))
