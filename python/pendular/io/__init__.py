"""File output of the experiments: atomic writes, tidy time-series tables, ParaView VTK.

Pure Python (numpy only); nothing here needs the compiled extension.
"""
