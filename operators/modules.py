"""(being written)"""
CLASSES = ()
