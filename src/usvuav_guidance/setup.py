from setuptools import find_packages, setup

package_name = 'usvuav_guidance'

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
    description='Asynchronous separate guidance (LVS, LVA) of usvuav',
    license='Apache-2.0',
    entry_points={
        'console_scripts': ['guidance = usvuav_guidance.guidance_node:main'],
        # the kinds of path (usvuav_msgs_py.registry), registered as an outside package's would be
        'usvuav.path': [
            'waypoints = usvuav_guidance.paths.waypoints:Waypoints',
            'yaw_rate_profile = usvuav_guidance.paths.yaw_rate_profile:YawRateProfileKind',
        ],
    },
)
