function v = version()
%OCEAN_NAV.VERSION The loaded library's version, 'MAJOR.MINOR.PATCH' (ocean_nav_version).
ocean_nav.load();
v = calllib('ocean_nav', 'ocean_nav_version');
end
