"""The paper's figures (`snod figures`): the analysis figures, the robot encounter figures, and
the one module that imports matplotlib (`plotting`)."""
