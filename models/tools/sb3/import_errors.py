"""The importer's one error type."""


class ImportFailure(Exception):
    """One line naming the part: 'policy.pth: ...', 'data: observation_space: ...'."""
