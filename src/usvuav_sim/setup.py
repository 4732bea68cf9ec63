from setuptools import find_packages, setup

package_name = 'usvuav_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=[
        'numpy',
        'scipy',
        'rosbags',
        'mcap',
        'matplotlib',
        'PyYAML',
        'distributed',
        'foxglove-sdk',
        'websockets',
    ],
    zip_safe=True,
    maintainer='usvuav developers',
    maintainer_email='dev@usvuav.invalid',
    description='Plant simulator (USV, UAV), environment, recorder and run tools of usvuav',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plant = usvuav_sim.nodes.plant_node:main',
            'recorder = usvuav_sim.nodes.recorder_node:main',
            'foxglove_bridge = usvuav_sim.nodes.foxglove_bridge_node:main',
            'usvuav-run = usvuav_sim.run.launcher:main',
            'usvuav-replay = usvuav_sim.bag.replay:main',
            'usvuav-topic = usvuav_sim.tools.topic:main',
            'usvuav-bag = usvuav_sim.bag.cli:main',
            'usvuav-report = usvuav_sim.analysis.report:main',
            'usvuav-campaign = usvuav_sim.campaign.cli:main',
            'usvuav-scenario = usvuav_sim.run.scenario:main',
            'usvuav-tls = usvuav_sim.campaign.tls:main',
            'usvuav-docs = usvuav_sim.docs.cli:main',
        ],
    },
)
