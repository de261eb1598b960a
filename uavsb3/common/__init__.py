"""Pieces shared by the package's algorithms (:mod:`uavsb3.common.recurrent`)."""
