"""The shells: the ``railvib`` command line and its subcommands, the paper's figures and the
plotting helpers. Nothing below imports them."""
