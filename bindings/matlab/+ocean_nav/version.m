function v = version()
%OCEAN_NAV.VERSION The library's version, 'MAJOR.MINOR.PATCH' (ocean_nav_version).
ocean_nav.init();
v = ocean_nav_mex('version');
end
