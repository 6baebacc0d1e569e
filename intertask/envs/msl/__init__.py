"""Middle Size League robot skills of seed 003 (Serra 2013): rotate (:mod:`.rotate`), its trainer and registry entry."""
