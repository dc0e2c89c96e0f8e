"""Packaging of hexapod_learner; identical in every package of the workspace."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'hexapod_learner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Hexapod demining maintainers',
    maintainer_email='hexapod-maintainers@example.org',
    description=('Gait decisions for the hexapod: exact heuristic, T-map production system, '
                 'Q-learning, composed controller, oracle, training and evaluation tools, '
                 'and the learner node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'learner_node = hexapod_learner.learner_node:main',
            'hexapod_train = hexapod_learner.tools.train:main',
            'hexapod_evaluate = hexapod_learner.tools.evaluate:main',
            'hexapod_bench = hexapod_learner.tools.bench:main',
            'hexapod_safety_audit = hexapod_learner.tools.safety_audit:main',
            'hexapod_eval_suite = hexapod_learner.tools.suite:main',
            'hexapod_tune = hexapod_learner.tools.tune:main',
            'hexapod_sweep_bench = hexapod_learner.tools.sweep_bench:main',
            'hexapod_sensing_figures = hexapod_learner.tools.sensing_figures:main',
            'hexapod_safe_bench = hexapod_learner.tools.safe_bench:main',
        ],
    },
)
