"""Stand-in for gtimer: rl_algorithm.py's timing stamps are no-ops here."""


def stamp(*args, **kwargs):
    pass


def reset():
    pass
