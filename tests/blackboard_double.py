"""Test double of the executive's blackboard for skill tests without a tree."""


class DictBlackboard:
    """Test double of the executive's blackboard: a plain dict."""

    def __init__(self):
        self.values = {}

    def get(self, key, default=None):
        return self.values.get(key, default)

    def set(self, key, value):
        self.values[key] = value
