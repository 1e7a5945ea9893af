"""FeatureExtractor: the scikit-learn transformer contract."""

import numpy as np
import pytest
from _synthetic import impulse_records
from sklearn.base import clone
from sklearn.pipeline import Pipeline
from sklearn.tree import DecisionTreeClassifier

from ballpass.diagnose.features import (
    GAIN_DEPENDENT_FEATURES,
    FeatureExtractor,
    extract_features,
    feature_names,
)
from ballpass.errors import InputError
from ballpass.simulate.catalogue import bearing_by_name

FS = 9000.0
GEOMETRY = bearing_by_name("6205")


def _data():
    faults = ["healthy", "outer", "inner"]
    x = np.concatenate([impulse_records(f, GEOMETRY, 30.0, n_records=4, snr_db=-3.0, seed=i)
                        for i, f in enumerate(faults)])
    return x, np.repeat(faults, 4)


def test_transformer_sits_in_a_pipeline_and_names_its_columns():
    x, y = _data()
    pipe = Pipeline([("features", FeatureExtractor(fs_hz=FS, shaft_hz=30.0, geometry=GEOMETRY)),
                     ("tree", DecisionTreeClassifier(random_state=0))])
    pipe.fit(x, y)
    assert (pipe.predict(x) == y).all()
    names = pipe.named_steps["features"].get_feature_names_out()
    assert list(names) == [c for c in feature_names() if c not in GAIN_DEPENDENT_FEATURES]
    assert pipe.named_steps["features"].transform(x).shape == (12, names.size)


def test_transform_equals_extract_features_and_pandas_output_works():
    x, _ = _data()
    columns = ["bpfo_clean_dominance_db", "bpfi_sb_db", "time_rms"]
    fe = FeatureExtractor(fs_hz=FS, shaft_hz=30.0, geometry=GEOMETRY, columns=columns).fit(x)
    expected = extract_features(x, FS, 30.0, GEOMETRY)[columns].to_numpy()
    np.testing.assert_allclose(fe.transform(x), expected)
    frame = clone(fe).set_output(transform="pandas").fit(x).transform(x)
    assert list(frame.columns) == columns


def test_parameters_round_trip_and_are_validated():
    fe = FeatureExtractor(fs_hz=12000.0, shaft_hz=29.5, geometry=GEOMETRY, harmonics=3, prewhiten=True)
    twin = clone(fe)
    assert twin.get_params() == fe.get_params()
    with pytest.raises(InputError, match="shaft_hz and geometry"):
        FeatureExtractor(fs_hz=FS).fit(np.zeros((1, 10)))
    with pytest.raises(InputError, match="unknown feature"):
        FeatureExtractor(shaft_hz=30.0, geometry=GEOMETRY, columns=["nope"]).fit(np.zeros((1, 10)))
    with pytest.raises(InputError, match="harmonics"):
        FeatureExtractor(shaft_hz=30.0, geometry=GEOMETRY, harmonics=0).fit(np.zeros((1, 10)))
    with pytest.raises(InputError, match=r"give \['time_rms'\] for one"):    # not read letter by letter
        FeatureExtractor(shaft_hz=30.0, geometry=GEOMETRY, columns="time_rms").fit(np.zeros((1, 10)))
    assert FeatureExtractor(shaft_hz=30.0, geometry=GEOMETRY).fit(np.zeros((3, 10))).n_features_in_ == 10
    three = FeatureExtractor(shaft_hz=30.0, geometry=GEOMETRY, harmonics=3).fit(None)
    assert len(three.get_feature_names_out()) == len(feature_names(3)) - len(GAIN_DEPENDENT_FEATURES)
