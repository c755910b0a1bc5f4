classdef Policy < handle
    %OCEAN_NAV.POLICY A learned policy loaded from ONNX (an OceanNavPolicy handle), released when
    %the object is deleted or cleared. Immutable; agents made from it keep the model.
    %   policy = ocean_nav.Policy('models/policy.onnx');                     % ONNX Runtime
    %   policy = ocean_nav.Policy('models/policy.onnx', 'backend', 'builtin');
    %   policy = ocean_nav.Policy(path, 'runtime_library_path', '/path/to/libonnxruntime.so');
    %ONNX Runtime is otherwise found through ORT_DYLIB_PATH or the system's library path.

    properties (SetAccess = private)
        Pointer     % lib.pointer to the OceanNavPolicy
        Info        % OceanNavPolicyInfo: patch_size, num_actions, history_length, dt_s, speed_mps, ...
        TurnRates   % the K actions' turn rates (rad/s)
    end

    methods
        function obj = Policy(path, varargin)
            ocean_nav.load();
            out = libstruct('OceanNavPolicyOptions');
            status = calllib('ocean_nav', 'ocean_nav_policy_options_default', out);
            ocean_nav.check(status, 'ocean_nav_policy_options_default');
            options = get(out);
            for k = 1:2:numel(varargin)
                switch lower(varargin{k})
                    case 'backend'
                        code = find(strcmpi(varargin{k + 1}, {'onnx_runtime', 'builtin'})) - 1;
                        if isempty(code)
                            error('ocean_nav:INVALID_ARGUMENT', 'backend is ''onnx_runtime'' or ''builtin''');
                        end
                        options.backend = int32(code);
                    case 'runtime_library_path'
                        options.runtime_library_path = char(varargin{k + 1});
                    case 'intra_op_threads'
                        options.intra_op_threads = int32(varargin{k + 1});
                    otherwise
                        error('ocean_nav:INVALID_ARGUMENT', 'no policy option ''%s''', varargin{k});
                end
            end
            handle = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_policy_load', char(path), options, handle);
            ocean_nav.check(status, 'ocean_nav_policy_load');
            obj.Pointer = handle.Value;
            info = libstruct('OceanNavPolicyInfo', struct('struct_size', ocean_nav.struct_size('OceanNavPolicyInfo')));
            needed = libpointer('uint64Ptr', uint64(0));
            status = calllib('ocean_nav', 'ocean_nav_policy_info', obj.Pointer, info, [], uint64(0), needed);
            if status ~= 3                                   % BUFFER_TOO_SMALL: K is known now
                ocean_nav.check(status, 'ocean_nav_policy_info');
            end
            k = double(needed.Value);
            rates = libpointer('doublePtr', zeros(1, k));
            status = calllib('ocean_nav', 'ocean_nav_policy_info', obj.Pointer, info, rates, uint64(k), needed);
            ocean_nav.check(status, 'ocean_nav_policy_info');
            obj.Info = get(info);
            obj.TurnRates = rates.Value;
        end

        function [patch, vehicle] = observe(obj, field, state, goal, t_s, speed_mps)
            %OBSERVE One observation as this policy's agents build it (ocean_nav_policy_observe):
            %patch is 3 x P x P single (current east, current north, map; rows south to north),
            %vehicle the V entries of the contract's vehicle layout, for the vehicle at state
            %[x_m, y_m, heading_rad] heading for goal [x, y] at t_s; speed_mps 0 (the default)
            %is the policy's training speed. The network takes the last history_length of them.
            if nargin < 6
                speed_mps = 0;
            end
            p = double(obj.Info.patch_size);
            v = double(obj.Info.vehicle_features);
            s = struct('x_m', state(1), 'y_m', state(2), 'heading_rad', state(3));
            patch_buffer = libpointer('singlePtr', zeros(1, 3 * p * p, 'single'));
            vehicle_buffer = libpointer('singlePtr', zeros(1, v, 'single'));
            status = calllib('ocean_nav', 'ocean_nav_policy_observe', obj.Pointer, field.Pointer, s, speed_mps, goal(1), goal(2), ...
                t_s, patch_buffer, uint64(3 * p * p), vehicle_buffer, uint64(v));
            ocean_nav.check(status, 'ocean_nav_policy_observe');
            % C order (channel, row, column) -> MATLAB's column-major 3 x P x P.
            patch = permute(reshape(patch_buffer.Value, [p, p, 3]), [3, 2, 1]);
            vehicle = vehicle_buffer.Value;
        end

        function delete(obj)
            %DELETE Releases the policy (ocean_nav_policy_free).
            if ~isempty(obj.Pointer) && libisloaded('ocean_nav')
                calllib('ocean_nav', 'ocean_nav_policy_free', obj.Pointer);
            end
            obj.Pointer = [];
        end
    end
end
