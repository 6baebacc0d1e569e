"""Middle Size League robot skills of seed 003 (Serra 2013): rotate (:mod:`.rotate`), dribble (:mod:`.dribble`),
receive (:mod:`.receive`), their trainer (:mod:`.training`), registry entry (:mod:`.task`), command line
(:mod:`.cli`) and Gymnasium faces (:mod:`.gym_env`); see docs/msl.md."""
