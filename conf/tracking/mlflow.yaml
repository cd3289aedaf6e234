# MLflow on an embedded store (no server): SQLite under outputs/, artifacts beside it.
#   mlflow ui --backend-store-uri sqlite:///outputs/mlflow.db
# A server is one override away: tracking.uri=http://HOST:5000
enabled: true
uri: sqlite:///outputs/mlflow.db
artifact_root: outputs/mlartifacts   # used when a new MLflow experiment is created
experiment: pushrec-${experiment.name} # multirun jobs share one MLflow experiment
