"""Qt views of the project: each panel observes :class:`sbgui.project.Project`."""
