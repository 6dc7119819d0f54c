"""The engine: the one declaration of the case options, the case layer (arguments resolved and
checked once), the sources of one axle, and predict and passage_signal on a case."""
