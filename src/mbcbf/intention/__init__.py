"""Driver-intention estimation (paper, "Intention Estimation"): an LSTM-DNN maps the last H+1
feature vectors gamma_t to a reward R_i per backup controller; kappa = argmax R is requested
from the Supervisor, which switches only when it is safe.

Modules: config (settings), features (gamma_t), dataset (episodes -> labelled windows),
model (LstmDnn, load_model), train, predictor (buffer + switching law), runtime (the one run-time
path: FeatureStream, IntentionEstimator; used by the selector, the node and the bag reader),
selector ("learned" for mbcbf.sim), families (training / held-out families), simdata (synthetic
data), bags (rosbag converter), pipeline (the CLI's steps, model card), cli (``mbcbf intent``), bench.
"""
from .config import DatasetConfig, FeatureConfig, IntentConfig, ModelConfig, PredictorConfig, TrainConfig
from .features import FEATURE_NAMES, features
from .model import IntentModel, LstmDnn, ModelLoadError, load_model, save_model
from .predictor import Predictor, SwitchingLaw

__all__ = [
    "DatasetConfig", "FEATURE_NAMES", "FeatureConfig", "IntentConfig", "IntentModel", "LstmDnn", "ModelConfig",
    "ModelLoadError", "Predictor", "PredictorConfig", "SwitchingLaw", "TrainConfig", "features", "load_model",
    "save_model",
]
