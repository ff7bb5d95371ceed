# The driver's label of the backup controller he or she intends, from the ground station.
Header header
int8 backup      # index of the backup controller
string source    # what produced the label, e.g. "joy_button", "keyboard", "scripted"
