# Intention estimator output: a reward in [0, 1] per backup controller.
Header header
float32[] rewards   # R_i, sigmoid outputs of the LSTM-DNN
int8 chosen         # the backup requested (argmax with hysteresis)
