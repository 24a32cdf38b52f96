"""The seed paper's own numbers (section "Deployment and Evaluation"), copied from its tables for side-by-side reports.

Fractions (0..1) where the paper prints percentages. Sources in the seed's LaTeX: end-to-end table
``tab:summary_performance_tables``, system performance ``tab:system_performance_tables``, mid-mission
``tbl:midmission``, and the actuation paragraph (median drop offsets). The static sensor baseline appears only in a
figure of the preliminary study (no printed numbers), so it has no seed values here.
"""

from __future__ import annotations

#: scenario -> system -> (precision, recall, F1, accuracy)
END_TO_END: dict[str, dict[str, tuple[float, float, float, float]]] = {
    "find_phone": {
        "camera": (0.3333, 0.2600, 0.2921, 0.3700),
        "arck": (0.6885, 0.8400, 0.7568, 0.7300),
        "flexifly": (1.0000, 0.8400, 0.9130, 0.9200),
    },
    "find_key": {
        "camera": (0.2667, 0.1000, 0.1455, 0.2167),
        "arck": (0.7805, 0.8000, 0.7901, 0.7167),
        "flexifly": (1.0000, 0.8000, 0.8889, 0.8667),
    },
    "sit_temperature": {
        "camera": (0.1591, 0.5600, 0.2478, 0.1748),
        "arck": (0.2347, 0.9200, 0.3740, 0.2524),
        "flexifly": (0.7667, 0.9200, 0.8364, 0.9126),
    },
    "sit_humidity": {
        "camera": (0.2045, 0.6667, 0.3130, 0.2100),
        "arck": (0.2581, 0.8889, 0.4000, 0.2800),
        "flexifly": (0.8276, 0.8889, 0.8571, 0.9200),
    },
    "sit_light": {
        "camera": (0.2088, 0.7917, 0.3304, 0.2596),
        "arck": (0.2062, 0.8333, 0.3306, 0.2212),
        "flexifly": (0.9524, 0.8333, 0.8889, 0.9519),
    },
    "faucet": {
        "camera": (0.7283, 0.7444, 0.7363, 0.6571),
        "arck": (0.8000, 0.9778, 0.8800, 0.8286),
        "flexifly": (0.9362, 0.9778, 0.9565, 0.9429),
    },
    "stove": {
        "camera": (0.6949, 0.5857, 0.6357, 0.5727),
        "arck": (0.7922, 0.8714, 0.8299, 0.7727),
        "flexifly": (0.9683, 0.8714, 0.9173, 0.9000),
    },
    "food_burning": {
        "camera": (0.4464, 0.6250, 0.5208, 0.4250),
        "arck": (0.5091, 0.7000, 0.5895, 0.5125),
        "flexifly": (0.9333, 0.7000, 0.8000, 0.8250),
    },
    "chemical_spill": {
        "camera": (0.1803, 0.5500, 0.2716, 0.3444),
        "arck": (0.2540, 0.8000, 0.3855, 0.4333),
        "flexifly": (0.8889, 0.8000, 0.8421, 0.9333),
    },
}

#: the seed's printed averages (macro means over the scenarios of a class), system -> class -> (P, R, F1, Acc)
END_TO_END_AVERAGES: dict[str, dict[str, tuple[float, float, float, float]]] = {
    "camera": {
        "ID": (0.2345, 0.4757, 0.2658, 0.2462),
        "State": (0.7116, 0.6651, 0.6860, 0.6149),
        "Surveillance": (0.3134, 0.5875, 0.3962, 0.3847),
        "all": (0.3118, 0.5174, 0.3446, 0.3217),
    },
    "arck": {
        "ID": (0.4336, 0.8564, 0.5303, 0.4401),
        "State": (0.7961, 0.9246, 0.8550, 0.8006),
        "Surveillance": (0.3815, 0.7500, 0.4875, 0.4729),
        "all": (0.4654, 0.8317, 0.5570, 0.4899),
    },
    "flexifly": {
        "ID": (0.9093, 0.8564, 0.8769, 0.9142),
        "State": (0.9522, 0.9246, 0.9369, 0.9214),
        "Surveillance": (0.9111, 0.7500, 0.8211, 0.8791),
        "all": (0.9193, 0.8479, 0.8778, 0.9080),
    },
}

#: the sensor the seed's FlexiFly used per scenario (column "Sensor Used")
SENSOR_USED: dict[str, str] = {
    "find_phone": "Drone Cam",
    "find_key": "Drone Cam",
    "sit_temperature": "Temperature",
    "sit_humidity": "Humidity",
    "sit_light": "Light Sensor",
    "faucet": "Humidity",
    "stove": "Temperature",
    "food_burning": "PM",
    "chemical_spill": "Gas (Alcohol)",
}

#: scenario (or class average) -> (user prompts per execution, executions per battery, execution time s)
PERFORMANCE: dict[str, tuple[float, float, float]] = {
    "find_phone": (1.0, 7, 44.4),
    "find_key": (1.0, 7, 46.0),
    "sit_temperature": (2.6, 3, 84.3),
    "sit_humidity": (1.9, 3, 87.7),
    "sit_light": (2.3, 4, 70.4),
    "ID": (1.8, 4.8, 66.6),
    "faucet": (1.0, 6, 49.5),
    "stove": (1.0, 5, 54.2),
    "State": (1.0, 5.5, 51.9),
    "food_burning": (3.1, 4, 62.5),
    "chemical_spill": (3.7, 5, 55.2),
    "Surveillance": (3.4, 4.5, 58.9),
    "all": (2.0, 4.9, 61.6),
}

#: in-the-wild table (``tbl:inthewild_deployment``): class -> (model time s, drone time s), the seed's only split
TIME_SPLIT_IN_THE_WILD: dict[str, tuple[float, float]] = {
    "ID": (0.51, 51.30),
    "State": (0.13, 37.20),
    "Surveillance": (0.21, 43.87),
    "Actuation": (0.27, 29.50),
}

#: actuation: median drop offset (m) from where the drone was supposed to drop its payload
ACTUATION_MEDIAN_OFFSET_M: dict[str, float] = {"poison": 0.091, "medicine": 0.103}

#: mid-mission: task -> (success P1, success P2, success total); 20 runs each in the seed
MIDMISSION: dict[str, tuple[float, float, float]] = {
    "T1": (1.00, 0.90, 0.90),
    "T2": (0.85, 1.00, 0.85),
    "T3": (0.95, 0.95, 0.90),
}
