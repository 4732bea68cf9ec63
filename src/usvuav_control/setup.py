from setuptools import find_packages, setup

package_name = 'usvuav_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['numpy'],
    zip_safe=True,
    maintainer='usvuav developers',
    maintainer_email='dev@usvuav.invalid',
    description='Control laws (the paper adaptive fuzzy DSC, classic baselines), links and controller nodes of usvuav',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'usv_controller = usvuav_control.nodes.usv_controller_node:main',
            'quantizer_channel = usvuav_control.nodes.quantizer_channel_node:main',
            'uav_controller = usvuav_control.nodes.uav_controller_node:main',
        ],
        # the extension points (usvuav_msgs_py.registry): the built-in laws and links register
        # here exactly as an outside package does in its own pyproject.toml
        'usvuav.ship_controller': [
            'adaptive_fuzzy_dsc = usvuav_control.laws.ship_fuzzy_dsc:FuzzyDscShipController',
            'los_pid = usvuav_control.laws.ship_los_pid:LosPidShipController',
        ],
        'usvuav.aircraft_controller': [
            'adaptive_fuzzy_dsc = usvuav_control.laws.aircraft_fuzzy_dsc:FuzzyDscAircraftController',
            'cascaded_pid = usvuav_control.laws.aircraft_cascaded_pid:CascadedPidAircraftController',
        ],
        'usvuav.link': [
            'hysteresis = usvuav_control.links.hysteresis:HysteresisQuantizer',
            'static_trigger = usvuav_control.links.static_trigger:StaticEventTrigger',
            'pass_through = usvuav_control.links.pass_through:PassThrough',
            'uniform = usvuav_control.links.uniform:UniformQuantizer',
            'logarithmic = usvuav_control.links.logarithmic:LogarithmicQuantizer',
        ],
    },
)
