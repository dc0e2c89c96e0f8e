"""Packaging of hexapod_msgs_py; identical in every package of the workspace."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'hexapod_msgs_py'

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
    description=('Shared typed contract of the hexapod demining walker: names, QoS, leg order, '
                 'action encoding and conversions to standard ROS messages.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'hexapod_echo = hexapod_msgs_py.echo:main',
        ],
    },
)
